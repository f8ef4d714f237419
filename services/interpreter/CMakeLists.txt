# afeis interpreter: the interpreter service (settings, core, DDS shell; docs/services.md).
add_library(afeis_interpreter_service STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/interpreter_settings.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/interpreter_core.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/signal_journal.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/interpreter_service.cpp)
target_include_directories(afeis_interpreter_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(afeis_interpreter_service PUBLIC afeis_node)
