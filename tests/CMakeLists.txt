add_subdirectory(interpreter)
add_subdirectory(recognition)
add_subdirectory(app)
add_subdirectory(fuzz)
