# One test binary per *_test.cpp file.
file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(_src ${_tests})
  get_filename_component(_name ${_src} NAME_WE)
  afeis_add_test(${_name} SOURCES ${_src} LINKS afeis_synth afeis_cnn afeis_segment afeis_camera afeis_pipeline
                 afeis_interpreter)
endforeach()
# The CNN's export test runs the exported model through OpenCV's cv::dnn.
if(TARGET cnn_export_test)
  target_link_libraries(cnn_export_test PRIVATE opencv_dnn)
endif()
# The synthetic diver's scripts are checked through the interpreter; its CLI
# test runs the afeis program.
if(TARGET synth_script_test)
  target_link_libraries(synth_script_test PRIVATE afeis_interpreter)
endif()
if(TARGET synth_cli_test)
  target_compile_definitions(synth_cli_test PRIVATE AFEIS_BINARY="$<TARGET_FILE:afeis>")
  add_dependencies(synth_cli_test afeis)
endif()
