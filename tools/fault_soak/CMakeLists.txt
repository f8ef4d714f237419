# fault_soak: kill -9 the real services at random moments of a running
# program, many times, and count what was lost or run twice (docs/faults.md).
add_executable(fault_soak ${CMAKE_CURRENT_SOURCE_DIR}/fault_soak.cpp)
target_link_libraries(fault_soak PRIVATE afeis_console afeis_launch afeis_interpreter_service afeis_interpreter
                      afeis_synth Threads::Threads)
target_include_directories(fault_soak PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)  # captured_launch.hpp
target_compile_definitions(fault_soak PRIVATE AFEIS_BINARY="$<TARGET_FILE:afeis>")
add_dependencies(fault_soak afeis)

# A slice in ctest: three trials, one kill of each service, aimed in turn
# (--aim mixed): the recognizer at a uniform moment, the interpreter while a
# statement is half signed, the vehicle while it runs the program. Seed 23
# puts the recognizer's kill mid-script (6.6 s) and aims the vehicle's at
# the program's first command (DOWN 1, 0.83 s), so that it lands inside it
# and the vehicle acks it interrupted (the soak's own run of 50 is in
# docs/faults.md). DDS domain 50.
if(AFEIS_INTEGRATION_TESTS)
  add_test(NAME fault_soak_slice
           COMMAND fault_soak --trials 3 --seed 23 --aim mixed --domain 50 --script tools/fault_soak/quick.script
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(fault_soak_slice PROPERTIES LABELS "integration;faults" TIMEOUT 300 RUN_SERIAL TRUE)
endif()
