# Tools beside the afeis program: the tether link emulator (docs/tether.md).
add_subdirectory(tether_link)
