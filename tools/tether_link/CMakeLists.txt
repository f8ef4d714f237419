# The tether tests' link emulator (docs/tether.md): afeis_tether_link, TUN
# devices in two namespaces and the forwarding thread between them, and the
# tether_link tool. POSIX and Linux only; no DDS.
add_library(afeis_tether_link STATIC tether_link.cpp)
target_include_directories(afeis_tether_link PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(afeis_tether_link PUBLIC afeis_common Threads::Threads)

add_executable(tether_link main.cpp)
target_link_libraries(tether_link PRIVATE afeis_tether_link)
