# Tests of afeis_common (flags, the YAML configuration reader, the journal and
# the file-system seam under it): one binary per *_test.cpp, named common_<file>.
file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(_src ${_tests})
  get_filename_component(_name ${_src} NAME_WE)
  afeis_add_test(common_${_name} SOURCES ${_src} LINKS afeis_common)
endforeach()
