# Integration tests: real services on a private DDS domain.

# The launcher, tested with real /bin/sh children.
afeis_add_test(launch_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/launch_test.cpp LINKS afeis_launch)
# GCC 12 at -O1 (the sanitizer build) warns that a LaunchFile's std::optional<std::string>
# members may be used uninitialized where the test sets them: a false positive.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/launch_test.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)

# The services' cores and settings, without a participant.
afeis_add_test(interpreter_core_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/interpreter_core_test.cpp
               LINKS afeis_interpreter_service afeis_vehicle_sim)
afeis_add_test(signal_journal_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/signal_journal_test.cpp
               LINKS afeis_interpreter_service)
afeis_add_test(vehicle_core_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/vehicle_core_test.cpp
               LINKS afeis_vehicle_service)
afeis_add_test(console_core_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/console_core_test.cpp
               LINKS afeis_console)
afeis_add_test(recognizer_core_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/recognizer_core_test.cpp
               LINKS afeis_recognizer_service)
afeis_add_test(preview_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/preview_test.cpp
               LINKS afeis_recognizer_service)
afeis_add_test(ids_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/ids_test.cpp
               LINKS afeis_interpreter_service afeis_vehicle_service)
# Participant ids claimed among real processes (fork) in a temporary directory.
afeis_add_test(participant_ids_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/participant_ids_test.cpp LINKS afeis_node)
afeis_add_test(vehicle_settings_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/vehicle_settings_test.cpp
               LINKS afeis_vehicle_service LABELS unit mavlink)

# The web console's JSON and its HTTP server (a real server on a free port,
# read with cpp-httplib's client), without DDS.
afeis_add_test(web_console_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/web_console_test.cpp
               LINKS afeis_console PkgConfig::HTTPLIB opencv_imgcodecs)
