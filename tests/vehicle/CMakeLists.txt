# Tests of the vehicle adapters, the executor and the program journal: one
# binary per *_test.cpp, named vehicle_<file>.
foreach(_name check_program_test sim_vehicle_test executor_test journal_test)
  afeis_add_test(vehicle_${_name}
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/${_name}.cpp
    LINKS afeis_vehicle_sim afeis_vehicle)
endforeach()
