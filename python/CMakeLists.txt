# The Python module `vantage` (pybind11 from Debian's pybind11-dev), built for Debian's
# /usr/bin/python3 unless Python_EXECUTABLE says otherwise. The package is laid out in
# <build>/python/vantage (PYTHONPATH=<build>/python) and installed to VANTAGE_PYTHON_INSTALL_DIR.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3.9 COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG)
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(WARNING "Vantage: the Python module is not built (needs python3-dev and pybind11-dev; scripts/setup.sh installs them)")
  return()
endif()

set(VANTAGE_PYTHON_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/python3/dist-packages" CACHE STRING
    "Where `cmake --install` puts the Python package vantage/, relative to the prefix")
set(VANTAGE_PYTHON_BUILD_DIR ${PROJECT_BINARY_DIR}/python/vantage)

pybind11_add_module(vantage_python MODULE NO_EXTRAS src/module.cpp src/bind_core.cpp src/bind_map.cpp src/bind_planning.cpp
                    src/bind_sim.cpp src/bind_recon.cpp)
target_link_libraries(vantage_python PRIVATE vantage::nbv vantage::recon vantage::sim nlohmann_json::nlohmann_json
                                             vantage_warnings)
file(RELATIVE_PATH VANTAGE_PYTHON_TO_LIB ${CMAKE_INSTALL_PREFIX}/${VANTAGE_PYTHON_INSTALL_DIR}/vantage
     ${CMAKE_INSTALL_FULL_LIBDIR})
set_target_properties(vantage_python PROPERTIES
  OUTPUT_NAME _vantage
  LIBRARY_OUTPUT_DIRECTORY ${VANTAGE_PYTHON_BUILD_DIR}
  INSTALL_RPATH "$ORIGIN/${VANTAGE_PYTHON_TO_LIB}")

# The pure-Python part, copied beside the extension.
set(VANTAGE_PYTHON_FILES __init__.py __init__.pyi py.typed ros.py)
foreach(f IN LISTS VANTAGE_PYTHON_FILES)
  configure_file(vantage/${f} ${VANTAGE_PYTHON_BUILD_DIR}/${f} COPYONLY)
  install(FILES vantage/${f} DESTINATION ${VANTAGE_PYTHON_INSTALL_DIR}/vantage COMPONENT python)
endforeach()
install(TARGETS vantage_python LIBRARY DESTINATION ${VANTAGE_PYTHON_INSTALL_DIR}/vantage COMPONENT python)

set(VANTAGE_PYTHON_EXECUTABLE ${Python_EXECUTABLE} PARENT_SCOPE)
set(VANTAGE_PYTHON_BUILT ON PARENT_SCOPE)
