# afeis_segment: glove colour → binary network input (the paper's pipeline).
add_library(afeis_segment STATIC src/segmentation.cpp)
target_include_directories(afeis_segment PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(afeis_segment PUBLIC afeis_common opencv_core opencv_imgproc)
