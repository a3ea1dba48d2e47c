# The dashboard's real-browser tests (label browser): one ctest running `node --test` in this folder
# against the built server and worker; skipped (exit 77) only when node or chromium is absent.
add_test(NAME browser_dashboard
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run.sh
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(browser_dashboard PROPERTIES
  LABELS browser
  TIMEOUT 300
  SKIP_RETURN_CODE 77
  # Its workers would compete with parallel ctest jobs for the same cores.
  RUN_SERIAL TRUE
  ENVIRONMENT "SJ_BINARY_DIR=${PROJECT_BINARY_DIR};SJ_ARTIFACT_DIR=${PROJECT_BINARY_DIR}/browser-artifacts")
