# afeis_node: what every service shares: the participant, typed readers and
# writers opened from topic descriptors on the profile file's QoS, the IDL <->
# library conversions, and the service skeleton (flags, log, stop, loop).
file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(afeis_node STATIC ${_sources})
target_include_directories(afeis_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(afeis_node PUBLIC afeis_idl afeis_common afeis_interpreter afeis_vehicle
                      Threads::Threads)
