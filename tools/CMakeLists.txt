# Tools that run the real system for longer than a test may (soaks); a short
# slice of each runs in ctest.
add_subdirectory(fault_soak)
