# Services: one folder per process (docs/dds.md). Only here does Fast DDS
# meet the libraries.
add_subdirectory(node)
add_subdirectory(launch)
add_subdirectory(recognizer)
add_subdirectory(interpreter)
add_subdirectory(vehicle)
add_subdirectory(console)
add_subdirectory(record)
add_subdirectory(demo)
