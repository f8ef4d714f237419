add_subdirectory(interpreter)
add_subdirectory(fuzz)
