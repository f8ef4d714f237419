# afeis_cnn: our own small CNN (layers, training, model files) on Eigen.
file(GLOB _cnn_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(_cnn_sources)
  add_library(afeis_cnn STATIC ${_cnn_sources})
  target_include_directories(afeis_cnn PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(afeis_cnn PUBLIC afeis_common Eigen3::Eigen Threads::Threads)
else()  # until the sources exist
  add_library(afeis_cnn INTERFACE)
endif()
