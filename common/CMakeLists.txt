# afeis_common: error values and command-line flags shared by every library
# and program. Standard library only.
add_library(afeis_common STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/flags.cpp)
target_include_directories(afeis_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
