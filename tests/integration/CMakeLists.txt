# Integration tests: real afeis service processes on a private DDS domain,
# started by the launcher; the test process is a DDS peer too.
afeis_add_test(system_test
  SOURCES system_test.cpp
  LINKS afeis_console afeis_launch afeis_interpreter
  LABELS integration)
target_compile_definitions(system_test PRIVATE AFEIS_BINARY="$<TARGET_FILE:afeis>")
add_dependencies(system_test afeis)
target_compile_definitions(system_test PRIVATE AFEIS_CYCLONE_PEER="$<TARGET_FILE:afeis-cyclone-vehicle>")
add_dependencies(system_test afeis-cyclone-vehicle)
