# afeis_trials: the paper's field trials on the synthetic diver, in-process
# and in simulated time (docs/field-trials.md); `afeis trials` is its command.
add_library(afeis_trials STATIC src/trials.cpp src/diver.cpp src/variants.cpp src/outcome.cpp)
target_include_directories(afeis_trials PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(afeis_trials PUBLIC afeis_interpreter afeis_pipeline afeis_synth afeis_segment afeis_cnn
                      Threads::Threads)
