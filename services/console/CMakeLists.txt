# afeis console: the text-mode topside view, and the Observer that the demo
# and the integration tests also read.
add_library(afeis_console_service STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/observer.cpp
            ${CMAKE_CURRENT_SOURCE_DIR}/src/console_service.cpp)
target_include_directories(afeis_console_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(afeis_console_service PUBLIC afeis_service)
