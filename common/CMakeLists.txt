# afeis_common: error values, command-line flags, the one reader of text inputs,
# the append-only journal (over a FileSystem seam), the YAML configuration
# reader and the data directory (data_dir.hpp), shared by every library and program.
# Standard library, POSIX and yaml-cpp only.
find_package(yaml-cpp REQUIRED)
add_library(afeis_common STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/file_system.cpp
            ${CMAKE_CURRENT_SOURCE_DIR}/src/flags.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/journal.cpp
            ${CMAKE_CURRENT_SOURCE_DIR}/src/config.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/text_file.cpp
            ${CMAKE_CURRENT_SOURCE_DIR}/src/files.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/data_dir.cpp)
target_include_directories(afeis_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(afeis_common PRIVATE yaml-cpp)
# data_dir()'s last resort: the source tree (the build tree's programs).
target_compile_definitions(afeis_common PRIVATE AFEIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
