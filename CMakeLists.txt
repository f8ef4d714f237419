# AFEIS over DDS: gesture-programmed underwater robots.
cmake_minimum_required(VERSION 3.22)
project(afeis VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Release, Debug, RelWithDebInfo or Sanitize" FORCE)
endif()

# Warnings are errors in CI (CI=true in the environment) unless told otherwise.
if(DEFINED ENV{CI})
  set(_afeis_werror_default ON)
else()
  set(_afeis_werror_default OFF)
endif()
option(AFEIS_WERROR "Treat compiler warnings as errors" ${_afeis_werror_default})
option(AFEIS_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(AFEIS_BENCH "Build the benchmarks" ON)
option(AFEIS_INTEGRATION_TESTS "Build the integration tests (the sanitizer build in CI runs only the unit tests)" ON)

# The Sanitize build type: AddressSanitizer + UndefinedBehaviorSanitizer, any error fatal.
set(_afeis_san "-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer")
set(CMAKE_CXX_FLAGS_SANITIZE "-O1 -g ${_afeis_san}" CACHE STRING "" FORCE)
set(CMAKE_EXE_LINKER_FLAGS_SANITIZE "${_afeis_san}" CACHE STRING "" FORCE)
set(CMAKE_SHARED_LINKER_FLAGS_SANITIZE "${_afeis_san}" CACHE STRING "" FORCE)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(AFEIS_WERROR)
  add_compile_options(-Werror)
endif()

enable_testing()
find_package(GTest REQUIRED)
find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio dnn highgui)
find_package(benchmark REQUIRED)

set(AFEIS_EMULATED_TIMEOUT_SCALE 4 CACHE STRING
    "Factor on each test's time limit when the tests run under CMAKE_CROSSCOMPILING_EMULATOR (qemu)")

# afeis_add_test(NAME SOURCES a.cpp ... LINKS lib ... [LABELS label ...] [TIMEOUT S] [SHARES_CPU]):
# one GoogleTest binary, its tests discovered by ctest, run from the source
# tree so golden files resolve. LABELS (default "unit") are what `ctest -L`
# selects: the sanitizer build runs `-L unit`; integration tests pass LABELS
# integration; MAVLink tests add mavlink (LABELS unit mavlink). TIMEOUT: each
# test's limit in seconds (default 120; times AFEIS_EMULATED_TIMEOUT_SCALE
# under an emulator).
# `ctest -j2` (the README's test command) runs unit tests two at a time and an
# integration test alone (RUN_SERIAL: its deadlines are for a quiet machine),
# unless it is SHARES_CPU: it mostly waits on a real-time simulation and may run
# beside one other test. With AFEIS_INTEGRATION_TESTS off an integration test's
# target is still defined (so its CMake lines stay valid) but not built.
# The labels are set by a ctest include file of our own on the tests that
# gtest_discover_tests listed in NAME_TESTS, not through its PROPERTIES: those
# go through a custom command and a generated script, where (cmake 3.25) a
# list value is split into separate arguments and only a generator-dependent
# number of backslashes before each ';' would survive.
function(afeis_add_test name)
  cmake_parse_arguments(T "SHARES_CPU" "TIMEOUT" "SOURCES;LINKS;LABELS" ${ARGN})
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  set(_time_scale 1)
  if(CMAKE_CROSSCOMPILING_EMULATOR)  # the arm64 build under qemu: the same work, slower
    set(_time_scale ${AFEIS_EMULATED_TIMEOUT_SCALE})
    math(EXPR T_TIMEOUT "${T_TIMEOUT} * ${_time_scale}")
  endif()
  set(_serial FALSE)
  if("integration" IN_LIST T_LABELS)
    if(NOT AFEIS_INTEGRATION_TESTS)
      add_executable(${name} EXCLUDE_FROM_ALL ${T_SOURCES})
      target_link_libraries(${name} PRIVATE ${T_LINKS} GTest::gtest GTest::gtest_main Threads::Threads)
      return()
    endif()
    if(NOT T_SHARES_CPU)
      set(_serial TRUE)
    endif()
  endif()
  add_executable(${name} ${T_SOURCES})
  if(name IN_LIST AFEIS_VEHICLE_TESTS)
    list(APPEND T_LABELS vehicle)
    add_dependencies(vehicle_tests ${name})
  endif()
  if(name IN_LIST AFEIS_VEHICLE_CI_TESTS)
    list(APPEND T_LABELS vehicle_ci)
    add_dependencies(vehicle_ci_tests ${name})
  endif()
  target_link_libraries(${name} PRIVATE ${T_LINKS} GTest::gtest GTest::gtest_main Threads::Threads)
  # AFEIS_TEST_TIME_SCALE: 1, or the emulated factor, for a test's own waits.
  target_compile_definitions(${name} PRIVATE AFEIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             AFEIS_TEST_TIME_SCALE=${_time_scale})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                       TEST_LIST ${name}_TESTS)
  # Included by ctest after the discovered tests (TEST_INCLUDE_FILES keeps order).
  set(_labels_file "${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake")
  file(WRITE "${_labels_file}"
       "if(DEFINED ${name}_TESTS)\n"
       "  set_tests_properties(\${${name}_TESTS} PROPERTIES LABELS [==[${T_LABELS}]==] TIMEOUT ${T_TIMEOUT}"
       " RUN_SERIAL ${_serial})\n"
       "endif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${_labels_file}")
endfunction()
include(GoogleTest)

# The vehicle-side tests, which the arm64 build runs under qemu
# (deploy/build-arm64.sh, docs/deploy.md "arm64"): afeis_add_test labels them
# `vehicle`; the target vehicle_tests builds them and the program. The CNN's
# kernels (NEON and portable) against the plain forward pass, segmentation,
# the recognizer's pipeline on the synthetic camera, the interpreter, the
# simulated vehicle, executor and FOLLOW's servo, the services' cores, and the real
# recognizer, interpreter and vehicle processes over DDS (snapshot_test).
set(AFEIS_VEHICLE_TESTS cnn_network_test segmentation_test pipeline_test recognizer_test interpreter_test
    vehicle_sim_vehicle_test vehicle_executor_test vehicle_follow_test interpreter_core_test vehicle_core_test
    recognizer_core_test snapshot_test)
add_custom_target(vehicle_tests)
# What CI runs of them (label vehicle_ci, target vehicle_ci_tests): the CNN's
# kernels, segmentation, the interpreter, and snapshot_test for the three
# services over DDS; the recognizer's long synthetic runs are left out.
set(AFEIS_VEHICLE_CI_TESTS cnn_network_test segmentation_test interpreter_test snapshot_test)
add_custom_target(vehicle_ci_tests)

add_subdirectory(common)
add_subdirectory(idl)
add_subdirectory(interpreter)
add_subdirectory(recognition)
add_subdirectory(vehicle_adapters)
add_subdirectory(recording)
add_subdirectory(services)
add_subdirectory(app)
add_subdirectory(deploy)
add_dependencies(vehicle_tests afeis)
add_dependencies(vehicle_ci_tests afeis)
add_subdirectory(tools)
if(AFEIS_BENCH)
  add_subdirectory(bench)
endif()
add_subdirectory(tests)
