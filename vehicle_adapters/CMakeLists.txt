# Vehicle adapters: the interface (include/afeis/vehicle), the executor, the
# program journal and FOLLOW's servo in afeis_vehicle; one folder per robot kind. Standard
# library only (+ what a robot's protocol needs, in its own folder).
add_library(afeis_vehicle STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/src/check_program.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/executor.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/follow.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/journal.cpp)
target_include_directories(afeis_vehicle PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(afeis_vehicle PUBLIC afeis_common afeis_interpreter)

add_subdirectory(sim)
add_subdirectory(mavlink)
