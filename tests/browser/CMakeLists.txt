# The web console in a real browser (tests/browser/README.md): console_test.mjs
# starts the real services of this build on private DDS domains 92 and 93 and
# drives Debian's chromium with playwright-core (tests/browser/node_modules,
# installed by deploy/install-deps.sh). Without node, the packages or chromium
# it fails and says to run deploy/install-deps.sh; it never skips.
if(NOT AFEIS_INTEGRATION_TESTS)
  return()
endif()
add_test(NAME browser_console_test
  COMMAND sh -c "command -v node >/dev/null 2>&1 || { echo 'browser_console_test: node is missing: run sudo bash deploy/install-deps.sh'; exit 1; }; exec node \"$@\"" sh
          ${CMAKE_CURRENT_SOURCE_DIR}/console_test.mjs
          --afeis $<TARGET_FILE:afeis> --source ${PROJECT_SOURCE_DIR} --domain 92
          --out ${CMAKE_CURRENT_BINARY_DIR}/screenshots
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(browser_console_test PROPERTIES LABELS "browser;integration" TIMEOUT 240 RUN_SERIAL TRUE)
