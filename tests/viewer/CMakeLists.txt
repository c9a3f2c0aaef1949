# The web viewer's own tests (viewer/: `npm ci` if needed, `npm run build`, `npm test`), run
# in Debian's headless chromium. Skipped (return code 77) when /usr/bin/chromium is absent.
find_program(VANTAGE_BASH bash REQUIRED)
add_test(NAME viewer_npm_test
  COMMAND ${VANTAGE_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/run-viewer-tests.sh
          ${PROJECT_SOURCE_DIR}/viewer ${CMAKE_CURRENT_BINARY_DIR}/test-output)
set_tests_properties(viewer_npm_test PROPERTIES
  SKIP_RETURN_CODE 77
  TIMEOUT 900
  RUN_SERIAL TRUE
  LABELS viewer)
