# Tests of the vehicle adapters, the executor, the program journal and FOLLOW's servo: one
# binary per *_test.cpp, named vehicle_<file>.
foreach(_name check_program_test sim_vehicle_test executor_test journal_test follow_test)
  afeis_add_test(vehicle_${_name}
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/${_name}.cpp
    LINKS afeis_vehicle_sim afeis_vehicle)
endforeach()

# The MAVLink codec: framing, signing and the messages, from hand-built frames.
afeis_add_test(vehicle_mavlink_codec_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/mavlink_codec_test.cpp
  LINKS afeis_mavlink
  LABELS unit mavlink)

# The MAVLink links over the real kernel (loopback UDP and TCP, a pseudo-terminal).
afeis_add_test(vehicle_mavlink_link_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/mavlink_link_test.cpp
  LINKS afeis_mavlink
  LABELS unit mavlink)

# The ArduSub adapter against the fake ArduSub (node-mavlink) in real time.
afeis_add_test(vehicle_mavlink_vehicle_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/mavlink_vehicle_test.cpp
  LINKS afeis_vehicle_mavlink
  LABELS integration mavlink)

# FOLLOW's closed loop in simulation: task 7 on the simulated vehicle, the
# synthetic diver swimming, the segmentation finding the glove (tools/follow).
afeis_add_test(vehicle_follow_loop_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/follow_loop_test.cpp
  LINKS afeis_follow_loop afeis_trials)
