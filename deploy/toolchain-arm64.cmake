# Cross-building AFEIS for arm64 (a Raspberry Pi 4 on the vehicle) with
# Debian's cross compiler against a sysroot of Debian's arm64 packages
# (docs/deploy.md, "arm64"). deploy/build-arm64.sh makes the sysroot and
# passes it:
#   cmake -S . -B build-arm64 -DCMAKE_TOOLCHAIN_FILE=deploy/toolchain-arm64.cmake \
#         -DAFEIS_ARM64_SYSROOT=/path/to/sysroot
# Test binaries run under qemu-user (CMAKE_CROSSCOMPILING_EMULATOR): ctest
# and gtest_discover_tests (which lists a binary's tests at build time) both
# go through it; programs the tests start (afeis) need the kernel's binfmt_misc
# entry for qemu-aarch64 and QEMU_LD_PREFIX, which build-arm64.sh sets.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(AFEIS_ARM64_SYSROOT "" CACHE PATH "Root of the arm64 Debian packages (libc6-dev, the -dev packages)")
if(NOT AFEIS_ARM64_SYSROOT)
  # try_compile projects see the cache variable only through the environment.
  set(AFEIS_ARM64_SYSROOT "$ENV{AFEIS_ARM64_SYSROOT}")
endif()
if(NOT AFEIS_ARM64_SYSROOT OR NOT EXISTS "${AFEIS_ARM64_SYSROOT}/usr/include/aarch64-linux-gnu")
  message(FATAL_ERROR "toolchain-arm64.cmake: AFEIS_ARM64_SYSROOT='${AFEIS_ARM64_SYSROOT}' is not an arm64 "
                      "sysroot (no usr/include/aarch64-linux-gnu): make one with deploy/build-arm64.sh")
endif()
set(ENV{AFEIS_ARM64_SYSROOT} "${AFEIS_ARM64_SYSROOT}")
set(CMAKE_TRY_COMPILE_PLATFORM_VARIABLES AFEIS_ARM64_SYSROOT)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_SYSROOT "${AFEIS_ARM64_SYSROOT}")
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

# Libraries, headers and CMake packages from the sysroot only; programs
# (fastddsgen, a Java tool that writes the IDL's C++) from the host.
set(CMAKE_FIND_ROOT_PATH "${AFEIS_ARM64_SYSROOT}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# pkg-config (cpp-httplib, zstd, lz4): the sysroot's .pc files, its paths
# prefixed with the sysroot.
set(ENV{PKG_CONFIG_SYSROOT_DIR} "${AFEIS_ARM64_SYSROOT}")
set(ENV{PKG_CONFIG_LIBDIR}
    "${AFEIS_ARM64_SYSROOT}/usr/lib/aarch64-linux-gnu/pkgconfig:${AFEIS_ARM64_SYSROOT}/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")

# The sysroot's shared libraries link against each other by soname: the
# linker must search the multiarch directories inside the sysroot.
set(_afeis_rpath_link "-Wl,-rpath-link,${AFEIS_ARM64_SYSROOT}/usr/lib/aarch64-linux-gnu")
string(APPEND _afeis_rpath_link " -Wl,-rpath-link,${AFEIS_ARM64_SYSROOT}/lib/aarch64-linux-gnu")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${_afeis_rpath_link}")
set(CMAKE_SHARED_LINKER_FLAGS_INIT "${_afeis_rpath_link}")

find_program(AFEIS_QEMU_AARCH64 qemu-aarch64-static)
if(AFEIS_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR "${AFEIS_QEMU_AARCH64};-L;${AFEIS_ARM64_SYSROOT}")
else()
  message(WARNING "toolchain-arm64.cmake: no qemu-aarch64-static (apt install qemu-user-static): the program "
                  "builds, the tests neither list nor run")
endif()
