# afeis_common: header-only error values shared by every library.
add_library(afeis_common INTERFACE)
target_include_directories(afeis_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
