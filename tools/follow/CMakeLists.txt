# afeis_follow_loop: FOLLOW's closed loop in one process and in simulated time
# (docs/follow.md): the synthetic diver swims, the camera on the simulated
# vehicle renders it, the segmentation finds the glove, the servo follows.
# follow_table prints the in-view fraction and distance kept for every
# standard path, following and holding station; tests/vehicle runs a slice.
add_library(afeis_follow_loop STATIC src/follow_loop.cpp)
target_include_directories(afeis_follow_loop PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(afeis_follow_loop PUBLIC afeis_vehicle_sim afeis_interpreter PRIVATE afeis_synth afeis_segment)

add_executable(follow_table src/follow_table.cpp)
target_link_libraries(follow_table PRIVATE afeis_follow_loop)
