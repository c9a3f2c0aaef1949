# One benchmark executable per module that has a hot loop.
foreach(module IN LISTS VANTAGE_MODULES)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
