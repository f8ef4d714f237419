# afeis_hand: the kinematic gloved hand, the 50 gestures, the hand rasterizer.
# afeis_synth: the underwater camera around it: scenes, nuisances, scripts,
# videos, datasets, the synthetic camera source.
file(GLOB _hand_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/hand/*.cpp)
add_library(afeis_hand STATIC ${_hand_sources})
target_include_directories(afeis_hand PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(afeis_hand PUBLIC afeis_common opencv_core opencv_imgproc Eigen3::Eigen)

file(GLOB _synth_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/scene/*.cpp)
if(_synth_sources)
  add_library(afeis_synth STATIC ${_synth_sources})
  target_link_libraries(afeis_synth PUBLIC afeis_hand afeis_frame_source opencv_imgcodecs opencv_videoio
                        Threads::Threads)
else()  # until the scene sources exist
  add_library(afeis_synth INTERFACE)
  target_link_libraries(afeis_synth INTERFACE afeis_hand)
endif()
