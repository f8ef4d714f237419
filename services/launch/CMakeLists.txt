# afeis_launch: `afeis launch FILE`, the launcher of per-host service sets
# (docs/launch.md). POSIX processes and yaml-cpp; no Fast DDS.
find_package(yaml-cpp REQUIRED)

add_library(afeis_launch STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/src/launch_file.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/launcher.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/launch_command.cpp)
target_include_directories(afeis_launch PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(afeis_launch PUBLIC afeis_common PRIVATE yaml-cpp Threads::Threads)
