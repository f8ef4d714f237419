# Tools beside the afeis program: soaks that run the real system for longer
# than a test may (a short slice of each runs in ctest), and the tether link
# emulator (docs/tether.md); trials/ is the library of `afeis trials` (docs/field-trials.md);
# follow/ is FOLLOW's closed loop in simulation and its table (docs/follow.md).
add_subdirectory(fault_soak)
add_subdirectory(tether_link)
add_subdirectory(trials)
add_subdirectory(follow)
