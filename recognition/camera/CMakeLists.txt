# afeis_frame_source: the camera interface alone (header only), which the
# synthetic diver's source implements without depending on the cameras.
add_library(afeis_frame_source INTERFACE)
target_include_directories(afeis_frame_source INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(afeis_frame_source INTERFACE afeis_common opencv_core)

# afeis_camera: every camera kind behind camera::FrameSource, and reconnection.
add_library(afeis_camera STATIC src/camera.cpp)
target_include_directories(afeis_camera PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(afeis_camera PUBLIC afeis_frame_source afeis_synth opencv_videoio opencv_imgcodecs opencv_imgproc)
