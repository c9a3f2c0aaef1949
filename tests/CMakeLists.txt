include(GoogleTest)
# Test-only helpers shared by the modules' tests (vantage_test/...).
include_directories(${CMAKE_CURRENT_SOURCE_DIR}/support)
# tests/ mirrors src/: one folder per module.
foreach(module IN LISTS VANTAGE_MODULES ITEMS cli viewer python cmake_export)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
