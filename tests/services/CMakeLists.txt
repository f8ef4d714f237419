# Integration tests: real services on a private DDS domain.

# The launcher, tested with real /bin/sh children.
afeis_add_test(launch_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/launch_test.cpp LINKS afeis_launch)
