# The Python module's pytest suite (Debian's python3-pytest), against the build tree's package,
# and the by-hand loop of examples/python.
if(NOT VANTAGE_PYTHON_BUILT)
  return()
endif()
set(VANTAGE_PYTHON_ENV "PYTHONPATH=${PROJECT_BINARY_DIR}/python;VANTAGE_CLI=$<TARGET_FILE:vantage>;OMP_NUM_THREADS=1")
add_test(NAME python_pytest
  COMMAND ${VANTAGE_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
add_test(NAME python_example_by_hand
  COMMAND ${VANTAGE_PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/reconstruct_by_hand.py --scans 4 --vertices 1000
          --save ${CMAKE_CURRENT_BINARY_DIR}/by_hand.ot
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(python_pytest python_example_by_hand PROPERTIES ENVIRONMENT "${VANTAGE_PYTHON_ENV}" TIMEOUT 600)
set_tests_properties(python_example_by_hand PROPERTIES PASS_REGULAR_EXPRESSION "wrote .*by_hand.ot")

# `pip install .` (pyproject.toml + setup.py) into fresh venvs of Debian's python3 and of a second
# interpreter if the machine has one with headers, each used from outside the source tree
# (tests/python/check_pip_install.py). Its CMake build folders are build-pip-<interpreter>/ in the
# source tree, beside build/, where ccache reuses the objects of the normal build.
add_test(NAME python_pip_install
  COMMAND ${VANTAGE_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_pip_install.py ${PROJECT_SOURCE_DIR})
set_tests_properties(python_pip_install PROPERTIES LABELS pip TIMEOUT 1200)
