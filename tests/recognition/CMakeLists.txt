# One test binary per *_test.cpp file.
file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(_src ${_tests})
  get_filename_component(_name ${_src} NAME_WE)
  afeis_add_test(${_name} SOURCES ${_src} LINKS afeis_synth afeis_cnn afeis_segment)
endforeach()
