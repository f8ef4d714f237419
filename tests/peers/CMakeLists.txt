# Third-party DDS peers speaking our IDL, and the tests that make AFEIS talk
# to them over real DDS (docs/cyclone-peer.md).
if(AFEIS_INTEGRATION_TESTS)
  add_subdirectory(cyclone)
else()
  add_subdirectory(cyclone EXCLUDE_FROM_ALL)  # only integration tests use it
endif()

# The Fast DDS side (our generated types, our profile file) against the
# Cyclone DDS vehicle, a real process on a private domain.
afeis_add_test(cyclone_interop_test
  SOURCES cyclone_interop_test.cpp
  LINKS afeis_idl
  LABELS integration)
target_compile_definitions(cyclone_interop_test PRIVATE
  AFEIS_CYCLONE_PEER="$<TARGET_FILE:afeis-cyclone-vehicle>")
add_dependencies(cyclone_interop_test afeis-cyclone-vehicle)

# Our MAVLink codec against node-mavlink (tests/peers/mavlink/README.md): every
# message both ways, signed and not; spawns `node` on PATH.
afeis_add_test(mavlink_codec_interop_test
  SOURCES mavlink_codec_interop_test.cpp
  LINKS afeis_mavlink afeis_common
  LABELS mavlink integration)
