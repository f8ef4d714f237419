# The Debian package in a clean Debian 12 root (package_test.sh; docs/deploy.md,
# "The package test"): cpack, mmdebstrap, apt, afeis demo, systemd-analyze
# verify. Needs root and, for a cold cache, the apt mirror. No DDS domain of
# the host's: the demo runs in a private network namespace.
if(NOT AFEIS_INTEGRATION_TESTS)
  return()
endif()
add_test(NAME package_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/out)
set_tests_properties(package_test PROPERTIES LABELS "package;integration" TIMEOUT 1200 RUN_SERIAL TRUE)
