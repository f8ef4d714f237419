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

# The real recognizer stopping on SIGTERM whatever its camera does (a BlueROV2
# stream from gst-launch-1.0 on loopback that stops, or never starts).
afeis_add_test(recognizer_stop_test
  SOURCES recognizer_stop_test.cpp
  LABELS integration)
target_compile_definitions(recognizer_stop_test PRIVATE AFEIS_BINARY="$<TARGET_FILE:afeis>")
add_dependencies(recognizer_stop_test afeis)

# The console stops when its standard output fails (a participant: not a unit test).
afeis_add_test(console_output_test SOURCES console_output_test.cpp LABELS integration)
target_compile_definitions(console_output_test PRIVATE AFEIS_BINARY="$<TARGET_FILE:afeis>")
add_dependencies(console_output_test afeis)

# Photos: the real recognizer saves a JPEG for each SNAPSHOT the real vehicle
# takes (vehicle/snapshots), the program signed by the synthetic diver.
afeis_add_test(snapshot_test SOURCES snapshot_test.cpp LINKS afeis_launch opencv_imgcodecs LABELS integration)
target_compile_definitions(snapshot_test PRIVATE AFEIS_BINARY="$<TARGET_FILE:afeis>")
add_dependencies(snapshot_test afeis)

# The MAVLink vehicle on the fake ArduSub through the whole system: ABORT, a
# cut heartbeat, a refused arm, the position estimate.
afeis_add_test(mavlink_system_test
  SOURCES mavlink_system_test.cpp
  LINKS afeis_console afeis_launch afeis_interpreter
  LABELS integration mavlink)
target_compile_definitions(mavlink_system_test PRIVATE AFEIS_BINARY="$<TARGET_FILE:afeis>")
add_dependencies(mavlink_system_test afeis)

# The paper's tasks by `afeis demo` on the fake ArduSub (up to ~2 min each,
# about half a core: two run side by side under ctest -j2).
afeis_add_test(mavlink_demo_test
  SOURCES mavlink_demo_test.cpp
  LINKS afeis_console afeis_launch afeis_interpreter
  LABELS integration mavlink
  TIMEOUT 200
  SHARES_CPU)
target_compile_definitions(mavlink_demo_test PRIVATE AFEIS_BINARY="$<TARGET_FILE:afeis>")
add_dependencies(mavlink_demo_test afeis)

# The topside's pictures: the real recognizer's camera/preview (rate, size,
# the frame's stamp) and the real interpreter's afeis/keymaps, read late.
afeis_add_test(topside_test SOURCES topside_test.cpp LINKS afeis_launch afeis_node opencv_imgcodecs
               LABELS integration)
target_compile_definitions(topside_test PRIVATE AFEIS_BINARY="$<TARGET_FILE:afeis>")
add_dependencies(topside_test afeis)

# `afeis demo --web`: the demo's own web console, read while the demo runs.
afeis_add_test(demo_web_test SOURCES demo_web_test.cpp LINKS PkgConfig::HTTPLIB LABELS integration)
target_compile_definitions(demo_web_test PRIVATE AFEIS_BINARY="$<TARGET_FILE:afeis>")
add_dependencies(demo_web_test afeis)

# The state directory at fault: corrupt and torn journal lines at start, and a
# full disk for real (the interpreter's and the vehicle's state directory on a
# 16 KiB tmpfs in a private mount namespace: root, as in CI).
afeis_add_test(state_faults_test SOURCES state_faults_test.cpp LINKS afeis_console afeis_launch
               LABELS integration faults)
target_compile_definitions(state_faults_test PRIVATE AFEIS_BINARY="$<TARGET_FILE:afeis>")
add_dependencies(state_faults_test afeis)

# DDS Security (docs/security.md): the material of `afeis security`, a real
# secure vehicle against four rogue participants and a replay, the demo
# secure end to end, the web console's token and HTTPS. Domains 60-69.
afeis_add_test(security_test SOURCES security_test.cpp
               LINKS afeis_console afeis_launch afeis_interpreter PkgConfig::HTTPLIB
               LABELS integration security)
target_compile_definitions(security_test PRIVATE AFEIS_BINARY="$<TARGET_FILE:afeis>")
add_dependencies(security_test afeis)

# afeis record / replay (docs/recording.md): a real recorder's files read by
# @mcap/core and @foxglove/omgidl-serialization (tests/peers/mcap/), a killed
# recorder's file, and the worked example recorded by the demo, replayed into
# a fresh interpreter and vehicle, and cut. Domains 40-49.
afeis_add_test(recording_test SOURCES recording_test.cpp LINKS afeis_console afeis_launch afeis_recording
               LABELS integration mcap TIMEOUT 180)
target_compile_definitions(recording_test PRIVATE AFEIS_BINARY="$<TARGET_FILE:afeis>")
add_dependencies(recording_test afeis)

# FOLLOW over DDS: task 7 signed, then the test is the camera (the synthetic
# diver rendered from the vehicle's vehicle/status pose, segmented) and the
# real vehicle service follows her boxes on gesture/frames. DDS domain 56.
afeis_add_test(follow_test
  SOURCES follow_test.cpp
  LINKS afeis_console afeis_launch afeis_interpreter afeis_follow_loop afeis_trials
  LABELS integration)
target_compile_definitions(follow_test PRIVATE AFEIS_BINARY="$<TARGET_FILE:afeis>")
add_dependencies(follow_test afeis)
