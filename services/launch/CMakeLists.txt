# afeis_launch: `afeis launch FILE`, the launcher of per-host service sets
# (docs/launch.md). POSIX processes and the YAML reader of afeis_common; no Fast DDS.
add_library(afeis_launch STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/launch_file.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/launcher.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/launch_command.cpp)
target_include_directories(afeis_launch PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(afeis_launch PUBLIC afeis_common PRIVATE Threads::Threads)
