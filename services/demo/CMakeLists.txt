# afeis demo: the all-in-one set with the synthetic diver and the simulated vehicle.
add_library(afeis_demo STATIC ${CMAKE_CURRENT_SOURCE_DIR}/demo.cpp)
target_link_libraries(afeis_demo PUBLIC afeis_console afeis_launch afeis_synth)
