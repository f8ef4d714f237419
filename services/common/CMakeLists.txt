# afeis_service: what every service shares: the participant, typed readers
# and writers on the profile file's QoS, the IDL <-> library conversions.
file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(afeis_service STATIC ${_sources})
target_include_directories(afeis_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(afeis_service PUBLIC afeis_idl afeis_common afeis_interpreter afeis_vehicle
                      Threads::Threads)
target_compile_definitions(afeis_service PRIVATE AFEIS_DEPLOY_DIR="${PROJECT_SOURCE_DIR}/deploy")
