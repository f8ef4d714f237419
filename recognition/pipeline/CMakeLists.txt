# afeis_pipeline: frame → gesture (segmentation + CNN), and the datasets of
# training and evaluation.
add_library(afeis_pipeline STATIC src/recognizer.cpp)
target_include_directories(afeis_pipeline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(afeis_pipeline PUBLIC afeis_segment afeis_cnn afeis_synth opencv_imgcodecs)
