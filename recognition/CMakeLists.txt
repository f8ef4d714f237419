# Recognition: segmentation (segment/), the synthetic diver (synth/), the CNN
# (cnn/). OpenCV, Eigen.
add_subdirectory(segment)
add_subdirectory(synth)
add_subdirectory(cnn)
add_subdirectory(camera)
add_subdirectory(pipeline)
