# Benchmarks (Google Benchmark): not tests; run by hand, see README "Where the
# numbers come from". One binary per *_bench.cpp.
file(GLOB _benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(_src ${_benches})
  get_filename_component(_name ${_src} NAME_WE)
  add_executable(${_name} ${_src})
  target_link_libraries(${_name} PRIVATE afeis_synth afeis_cnn afeis_interpreter benchmark::benchmark)
  target_compile_definitions(${_name} PRIVATE AFEIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
