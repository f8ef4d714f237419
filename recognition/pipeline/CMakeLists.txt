# afeis_recognition: frame → gesture (segmentation + CNN), and the datasets of
# training and evaluation.
add_library(afeis_recognition STATIC src/recognizer.cpp)
target_include_directories(afeis_recognition PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(afeis_recognition PUBLIC afeis_segment afeis_cnn afeis_synth opencv_imgcodecs)
target_compile_definitions(afeis_recognition PRIVATE AFEIS_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
