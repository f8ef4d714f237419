# Two hosts over a bad tether (docs/tether.md): the shipped vehicle and
# topside launch files in two network namespaces joined by the userspace
# link of tools/tether_link. Needs root; DDS domains 70-79.
afeis_add_test(tether_test
  SOURCES tether_test.cpp tether_link_test.cpp
  LINKS afeis_console afeis_launch afeis_node afeis_tether_link
  LABELS integration tether
  TIMEOUT 150)
target_compile_definitions(tether_test PRIVATE AFEIS_BINARY="$<TARGET_FILE:afeis>")
add_dependencies(tether_test afeis)
