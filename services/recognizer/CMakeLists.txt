# afeis recognizer: the recognizer service (settings, core, DDS shell; docs/services.md).
add_library(afeis_recognizer_service STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/recognizer_settings.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/recognizer_core.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/preview.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/recognizer_service.cpp)
target_include_directories(afeis_recognizer_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(afeis_recognizer_service PUBLIC afeis_node afeis_pipeline afeis_camera)
