# afeis vehicle: the vehicle service and the adapters it hosts.
add_library(afeis_vehicle_service STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/vehicle_service.cpp)
target_link_libraries(afeis_vehicle_service PUBLIC afeis_service afeis_vehicle_sim)
