# Benchmarks (Google Benchmark, or a tool that prints a table): not tests; run by hand, see README "Where the
# numbers come from". One binary per *_bench.cpp.
file(GLOB _benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(_src ${_benches})
  get_filename_component(_name ${_src} NAME_WE)
  add_executable(${_name} ${_src})
  target_link_libraries(${_name} PRIVATE afeis_synth afeis_cnn afeis_interpreter benchmark::benchmark)
  target_compile_definitions(${_name} PRIVATE AFEIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
# These run the same weights through OpenCV's cv::dnn.
target_link_libraries(cnn_bench PRIVATE opencv_dnn)
target_link_libraries(frame_path_bench PRIVATE opencv_dnn afeis_pipeline)
# The DDS benchmark starts a real afeis interpreter and speaks the topics itself.
target_link_libraries(dds_bench PRIVATE afeis_node afeis_launch afeis_vehicle_sim PkgConfig::HTTPLIB)
target_compile_definitions(dds_bench PRIVATE AFEIS_BINARY="$<TARGET_FILE:afeis>")
add_dependencies(dds_bench afeis)
# The recorder's throughput (afeis_recording, the CDR of the generated types),
# and with --demo its CPU beside real `afeis demo` runs.
target_link_libraries(recording_bench PRIVATE afeis_record)
target_compile_definitions(recording_bench PRIVATE AFEIS_BINARY="$<TARGET_FILE:afeis>")
add_dependencies(recording_bench afeis)
