# afeis console: the text-mode topside view and the web console (settings,
# core, DDS shell; docs/services.md, docs/web-console.md), and the Observer
# that the demo and the integration tests also read.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

# The page, compiled in (web_assets.hpp).
set(_web_files
  ${CMAKE_CURRENT_SOURCE_DIR}/web/index.html
  ${CMAKE_CURRENT_SOURCE_DIR}/web/app.js
  ${CMAKE_CURRENT_SOURCE_DIR}/web/style.css)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp "-DFILES=${_web_files}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_web_assets.cmake
  DEPENDS ${_web_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_web_assets.cmake
  COMMENT "Embedding the web console's page"
  VERBATIM)

add_library(afeis_console STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/console_settings.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/console_core.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/observer.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/web_state.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/web_server.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/web_console.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/console_service.cpp)
target_include_directories(afeis_console PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(afeis_console PUBLIC afeis_node PRIVATE afeis_synth PkgConfig::HTTPLIB)
