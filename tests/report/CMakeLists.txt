# explore report: the page of a bench and of a run, opened in headless Chromium
# (Debian's chromium, which tools/test installs). Skipped (exit 77) with a message
# when there is no chromium; `ctest -LE browser` leaves it out.
add_test(NAME report.browser
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_report.sh
    $<TARGET_FILE:explore_cli> ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(report.browser PROPERTIES
  TIMEOUT 600 LABELS "report;browser" SKIP_RETURN_CODE 77)
