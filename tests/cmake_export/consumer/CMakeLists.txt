# A project of someone else's that uses an installed Vantage.
cmake_minimum_required(VERSION 3.16)
project(vantage_consumer LANGUAGES CXX)
find_package(Vantage 0.1 CONFIG REQUIRED)

# Every installed public header: one source per module including all of its headers, so that
# they must compile with nothing but the package's include path (no source tree, no internals).
get_filename_component(VANTAGE_PREFIX "${Vantage_DIR}/../../.." ABSOLUTE)
file(GLOB VANTAGE_MODULE_DIRS LIST_DIRECTORIES true ${VANTAGE_PREFIX}/include/vantage/*)
set(HEADER_SOURCES)
foreach(dir IN LISTS VANTAGE_MODULE_DIRS)
  get_filename_component(module ${dir} NAME)
  file(GLOB headers RELATIVE ${VANTAGE_PREFIX}/include ${dir}/*.h)
  set(text "")
  foreach(h IN LISTS headers)
    string(APPEND text "#include <${h}>\n")
  endforeach()
  set(src ${CMAKE_CURRENT_BINARY_DIR}/headers/${module}.cpp)
  file(WRITE ${src} "${text}${text}")  # twice: the include guards hold
  list(APPEND HEADER_SOURCES ${src})
endforeach()
list(LENGTH HEADER_SOURCES n)
if(n LESS 13)
  message(FATAL_ERROR "expected the headers of 13 modules under ${VANTAGE_PREFIX}/include/vantage, found ${n}")
endif()
add_library(every_header OBJECT ${HEADER_SOURCES})
target_link_libraries(every_header PRIVATE vantage::vantage)

add_executable(vantage_consumer main.cpp)
target_link_libraries(vantage_consumer PRIVATE vantage::nbv)
target_compile_features(vantage_consumer PRIVATE cxx_std_20)
