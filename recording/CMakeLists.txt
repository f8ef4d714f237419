# afeis_recording: MCAP files, written and read from the format's
# specification (docs/recording.md). No DDS; zstd and LZ4 from Debian.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(afeis_recording STATIC ${_sources})
target_include_directories(afeis_recording PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(afeis_recording PUBLIC afeis_common PRIVATE PkgConfig::ZSTD PkgConfig::LZ4)
