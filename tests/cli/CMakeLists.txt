# End-to-end tests of the command-line tool: exit codes, messages and the files it writes.
add_test(NAME cli_errors COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_errors.sh $<TARGET_FILE:vantage>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
add_test(NAME cli_scan_plan COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_scan_plan.sh $<TARGET_FILE:vantage>
         ${CMAKE_CURRENT_BINARY_DIR}/scan_plan WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
add_test(NAME cli_quick_studies COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_quick_studies.sh $<TARGET_FILE:vantage>
         ${CMAKE_CURRENT_BINARY_DIR}/studies WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_errors cli_scan_plan PROPERTIES TIMEOUT 300)
set_tests_properties(cli_quick_studies PROPERTIES TIMEOUT 900)
add_test(NAME cli_robustness COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_robustness.sh $<TARGET_FILE:vantage>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_robustness PROPERTIES TIMEOUT 600)
