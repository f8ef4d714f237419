# Tests of afeis_recording (the MCAP writer and reader), without DDS.
afeis_add_test(recording_mcap_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/mcap_test.cpp LINKS afeis_recording)
afeis_add_test(recording_idl_schema_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/idl_schema_test.cpp LINKS afeis_recording)
