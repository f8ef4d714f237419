# afeis_camera: every camera kind behind synth::FrameSource, and reconnection.
add_library(afeis_camera STATIC src/camera.cpp)
target_include_directories(afeis_camera PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(afeis_camera PUBLIC afeis_synth opencv_videoio opencv_imgcodecs opencv_imgproc)
