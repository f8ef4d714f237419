# afeis_interpreter: keymaps, the AFEIS parser and evaluator, the confirmation
# filter. Standard library only.
file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(afeis_interpreter STATIC ${_sources})
target_include_directories(afeis_interpreter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(afeis_interpreter PUBLIC afeis_common)
