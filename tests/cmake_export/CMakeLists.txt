# The installed package, as a parent project sees it: `cmake --install` into a prefix inside the
# build tree, then a separate CMake project (consumer/) that find_package(Vantage CONFIG REQUIRED)s
# it, includes every installed header, loads a robot and a map, plans and checks the path; and
# the Python module imported from the same prefix.
set(PREFIX ${CMAKE_CURRENT_BINARY_DIR}/prefix)
set(CONSUMER_BUILD ${CMAKE_CURRENT_BINARY_DIR}/consumer-build)
add_test(NAME cmake_export_install
  COMMAND bash -c "rm -rf \"$1\" \"$2\" && exec \"$3\" --install \"$4\" --prefix \"$1\"" install
          ${PREFIX} ${CONSUMER_BUILD} ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR})
add_test(NAME cmake_export_configure
  COMMAND ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_SOURCE_DIR}/consumer -B ${CONSUMER_BUILD}
          -DCMAKE_PREFIX_PATH=${PREFIX} -DCMAKE_BUILD_TYPE=Debug -G ${CMAKE_GENERATOR}
          -DCMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER})
add_test(NAME cmake_export_build COMMAND ${CMAKE_COMMAND} --build ${CONSUMER_BUILD} -j 2)
# The data folder must be found next to the installed libraries, not through the environment.
add_test(NAME cmake_export_run COMMAND ${CMAKE_COMMAND} -E env --unset=VANTAGE_DATA_DIR --unset=VANTAGE_VIEWER_DIR
         ${CONSUMER_BUILD}/vantage_consumer ${CMAKE_CURRENT_BINARY_DIR}/consumer-map.ot)
add_test(NAME cmake_export_layout
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_layout.sh ${PREFIX} ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(cmake_export_install PROPERTIES FIXTURES_SETUP vantage_installed)
set_tests_properties(cmake_export_configure PROPERTIES FIXTURES_REQUIRED vantage_installed FIXTURES_SETUP vantage_consumer_configured)
set_tests_properties(cmake_export_build PROPERTIES FIXTURES_REQUIRED "vantage_installed;vantage_consumer_configured"
                     FIXTURES_SETUP vantage_consumer_built TIMEOUT 600)
set_tests_properties(cmake_export_run PROPERTIES FIXTURES_REQUIRED "vantage_installed;vantage_consumer_built"
                     PASS_REGULAR_EXPRESSION "path of [0-9]+ states checked")
set_tests_properties(cmake_export_layout PROPERTIES FIXTURES_REQUIRED vantage_installed)
if(VANTAGE_PYTHON_BUILT)
  include(GNUInstallDirs)
  add_test(NAME cmake_export_python
    COMMAND ${CMAKE_COMMAND} -E env --unset=VANTAGE_DATA_DIR PYTHONPATH=${PREFIX}/${VANTAGE_PYTHON_INSTALL_DIR}
            ${VANTAGE_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/installed_example.py ${PREFIX}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(cmake_export_python PROPERTIES FIXTURES_REQUIRED vantage_installed TIMEOUT 600
                       PASS_REGULAR_EXPRESSION "imported from the prefix")
endif()
