# afeis_vehicle_sim: the simulated vehicle (afeis/vehicle/sim.hpp).
add_library(afeis_vehicle_sim STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/sim_vehicle.cpp)
target_include_directories(afeis_vehicle_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(afeis_vehicle_sim PUBLIC afeis_vehicle)
