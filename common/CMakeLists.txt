# afeis_common: error values, command-line flags, the one reader of text inputs,
# the append-only journal (over a FileSystem seam) and the YAML configuration
# reader, shared by every library and program.
# Standard library, POSIX and yaml-cpp only.
find_package(yaml-cpp REQUIRED)
add_library(afeis_common STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/file_system.cpp
            ${CMAKE_CURRENT_SOURCE_DIR}/src/flags.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/journal.cpp
            ${CMAKE_CURRENT_SOURCE_DIR}/src/config.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/text_file.cpp
            ${CMAKE_CURRENT_SOURCE_DIR}/src/files.cpp)
target_include_directories(afeis_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(afeis_common PRIVATE yaml-cpp)
