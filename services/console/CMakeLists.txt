# afeis console: the text-mode topside view (settings, core, DDS shell;
# docs/services.md), and the Observer that the demo and the integration tests
# also read.
add_library(afeis_console STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/console_settings.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/console_core.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/observer.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/console_service.cpp)
target_include_directories(afeis_console PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(afeis_console PUBLIC afeis_node)
