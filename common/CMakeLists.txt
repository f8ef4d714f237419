# afeis_common: error values, command-line flags and the append-only journal
# shared by every library and program. Standard library and POSIX only.
add_library(afeis_common STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/flags.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/journal.cpp)
target_include_directories(afeis_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
