# afeis interpreter: the interpreter service.
add_library(afeis_interpreter_service STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/interpreter_service.cpp)
target_link_libraries(afeis_interpreter_service PUBLIC afeis_service)
