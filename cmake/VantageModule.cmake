# vantage_module(NAME SOURCES ... PUBLIC_DEPS ... PRIVATE_DEPS ...)
# Declares the library target vantage_<NAME> (alias vantage::<NAME>) for the folder src/<NAME>.
function(vantage_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(vantage_${name} ${ARG_SOURCES})
  add_library(vantage::${name} ALIAS vantage_${name})
  target_include_directories(vantage_${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>)
  target_link_libraries(vantage_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS} vantage_warnings)
  set_target_properties(vantage_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# vantage_test(NAME SOURCES ... DEPS ...): a GoogleTest executable registered with CTest.
function(vantage_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest_main vantage_warnings)
  target_compile_definitions(${name} PRIVATE VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_BINARY_DIR} DISCOVERY_TIMEOUT 60)
endfunction()

# vantage_bench(NAME SOURCES ... DEPS ...): a Google Benchmark executable.
function(vantage_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} benchmark::benchmark vantage_warnings)
  target_compile_definitions(${name} PRIVATE VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()
