# afeis recognizer: the recognizer service.
add_library(afeis_recognizer_service STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/recognizer_service.cpp)
target_link_libraries(afeis_recognizer_service PUBLIC afeis_service afeis_recognition afeis_camera)
