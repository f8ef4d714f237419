# The `afeis` program: one binary, one subcommand per job.
file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_executable(afeis ${_sources})
target_include_directories(afeis PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(afeis PRIVATE afeis_interpreter afeis_segment afeis_synth afeis_cnn afeis_pipeline
                      afeis_recognizer_service afeis_interpreter_service afeis_vehicle_service
                      afeis_console afeis_demo afeis_launch afeis_record afeis_trials opencv_imgcodecs)
# Not opencv_highgui: `afeis collect` loads it for its window at run time
# (src/highgui_window.hpp), so that the services do not load it and Qt.
target_link_libraries(afeis PRIVATE ${CMAKE_DL_LIBS})
