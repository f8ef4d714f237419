# Recognition: the synthetic diver (synth/) and the CNN (cnn/). OpenCV, Eigen.
add_subdirectory(synth)
add_subdirectory(cnn)
