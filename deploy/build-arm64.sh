#!/usr/bin/env bash
# Cross-builds AFEIS for arm64 (the vehicle's Raspberry Pi 4) on an x86-64
# Debian 12 host and runs its tests under qemu-user (docs/deploy.md, "arm64").
# Leaves the program at build-arm64/app/afeis.
#
# Usage (as root: it installs packages and registers qemu with binfmt_misc):
#   bash deploy/build-arm64.sh [--targets all|vehicle|ci] [--test none|ci|vehicle|all] [--package] [-j N]
#     --targets all      every target of the project (default)
#     --targets vehicle  the program and the vehicle-side tests (target vehicle_tests)
#     --targets ci       the program and CI's part of them (target vehicle_ci_tests)
#     --test none        build only (default)
#     --test ci          CI's vehicle-side tests under qemu (ctest -L vehicle_ci)
#     --test vehicle     every vehicle-side test under qemu (ctest -L vehicle)
#     --test all         every unit test and the vehicle-side tests
#     --package          then the Debian package: build-arm64/afeis_<version>_arm64.deb
#     -j N               build jobs (default 2)
# The test lists are AFEIS_VEHICLE_TESTS and AFEIS_VEHICLE_CI_TESTS in
# CMakeLists.txt.
#
# The arm64 libraries come in a sysroot (build-arm64/sysroot) that mmdebstrap
# extracts from Debian's arm64 packages: no maintainer scripts run and the
# host's dpkg is not touched (docs/deploy.md says why not multiarch). It is
# made once and reused while its package list is the same.
set -euo pipefail

root="$(cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/.." && pwd)"
out="$root/build-arm64"
sysroot="$out/sysroot"

targets=all
tests=none
package=0
jobs=2
while [[ $# -gt 0 ]]; do
  case $1 in
    --targets) targets=${2:-}; shift 2 ;;
    --test) tests=${2:-}; shift 2 ;;
    -j) jobs=${2:-}; shift 2 ;;
    -j*) jobs=${1#-j}; shift ;;
    --package) package=1; shift ;;
    -h|--help) sed -n '2,18p' "$0"; exit 0 ;;
    *) echo "build-arm64: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
case $targets in all|vehicle|ci) ;; *) echo "build-arm64: --targets '$targets': want all, vehicle or ci" >&2; exit 2 ;; esac
case $tests in none|ci|vehicle|all) ;; *) echo "build-arm64: --test '$tests': want none, ci, vehicle or all" >&2; exit 2 ;; esac
if ! [[ $jobs =~ ^[1-9][0-9]*$ ]]; then
  echo "build-arm64: -j '$jobs': want a positive number" >&2
  exit 2
fi
if [[ ($targets == vehicle && $tests == all) || ($targets == ci && $tests != none && $tests != ci) ]]; then
  echo "build-arm64: --test $tests needs more than --targets $targets" >&2
  exit 2
fi

# The arm64 packages the build links against (their dependencies come too).
SYSROOT_PACKAGES=(
  libc6-dev libstdc++-12-dev libgcc-12-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libopencv-dev libeigen3-dev libyaml-cpp-dev
  libfastrtps-dev libfastcdr-dev cyclonedds-dev
  libssl-dev libcpp-httplib-dev libzstd-dev liblz4-dev
)
# On the host: the cross compiler, qemu, mmdebstrap; the build's host tools
# (fastddsgen, idlc, cmake) come with deploy/install-deps.sh.
HOST_PACKAGES=(g++-aarch64-linux-gnu qemu-user-static mmdebstrap)

if [[ ${EUID:-$(id -u)} -ne 0 ]]; then
  echo "build-arm64: must run as root (try: sudo bash $0)" >&2
  exit 1
fi

bash "$root/deploy/install-deps.sh"
missing=()
for pkg in "${HOST_PACKAGES[@]}"; do
  [[ "$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)" == "install ok installed" ]] || missing+=("$pkg")
done
if [[ ${#missing[@]} -gt 0 ]]; then
  echo "build-arm64: apt-get install ${missing[*]}"
  apt-get update
  DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${missing[@]}"
fi

# The sysroot: remade when the package list (or what is kept of it) changes.
stamp="$sysroot/.afeis-packages"
want="${SYSROOT_PACKAGES[*]} (and their shlibs)"
if [[ ! -f $stamp || "$(cat "$stamp")" != "$want" ]]; then
  echo "build-arm64: making the arm64 sysroot in $sysroot"
  rm -rf "$sysroot" "$sysroot.tmp"
  mkdir -p "$out"
  # The host's own Debian sources, so that the arm64 libraries are the
  # versions of the host's (fastddsgen's code must match libfastrtps).
  sources=()
  if [[ -f /etc/apt/sources.list.d/debian.sources ]]; then
    sources=(/etc/apt/sources.list.d/debian.sources)
  fi
  include=$(IFS=,; echo "${SYSROOT_PACKAGES[*]}")
  mmdebstrap --variant=extract --architectures=arm64 --include="$include" --skip=cleanup/apt/cache \
    bookworm "$sysroot.tmp" "${sources[@]}"
  # The packages' shlibs entries ("libopencv_core 406 libopencv-core406 (>=
  # ...)"), for the arm64 package's Depends (deploy/cross-depends.cmake.in):
  # without a dpkg database in the sysroot, dpkg-shlibdeps cannot find them.
  for deb in "$sysroot.tmp"/var/cache/apt/archives/*.deb; do
    dpkg-deb --info "$deb" shlibs 2>/dev/null || true
  done | grep -v '^udeb:' | sort -u >"$sysroot.tmp/.afeis-shlibs"
  rm -f "$sysroot.tmp"/var/cache/apt/archives/*.deb
  if [[ ! -s $sysroot.tmp/.afeis-shlibs ]]; then
    echo "build-arm64: no shlibs entry in the sysroot's packages" >&2
    exit 1
  fi
  # Two fix-ups. Some packages' CMake files name their libraries by absolute
  # paths (/usr/lib/aarch64-linux-gnu/libfastcdr.so...): point those into the
  # sysroot.
  grep -rlE '/usr/(lib|include)' "$sysroot.tmp/usr/lib/aarch64-linux-gnu/cmake" "$sysroot.tmp/usr/share/eigen3/cmake" |
    xargs -r sed -i 's#\([";[:space:](]\)/usr/\(lib\|include\)#\1${CMAKE_SYSROOT}/usr/\2#g'
  # The BLAS and LAPACK sonames (OpenCV's and Armadillo's) are links that
  # update-alternatives, a maintainer script, would make: make them here.
  for lib in blas/libblas.so.3 lapack/liblapack.so.3; do
    ln -sfn "$lib" "$sysroot.tmp/usr/lib/aarch64-linux-gnu/${lib#*/}"
  done
  echo "$want" >"$sysroot.tmp/.afeis-packages"
  mv "$sysroot.tmp" "$sysroot"
else
  echo "build-arm64: reusing the arm64 sysroot in $sysroot"
fi

# Programs started by the tests (afeis, the Cyclone peer) are arm64 too: the
# kernel runs them through qemu when binfmt_misc has an entry for arm64 ELF
# files (qemu-user-static's own, from /usr/lib/binfmt.d), and qemu finds the
# arm64 libraries through QEMU_LD_PREFIX.
if [[ $tests != none && ! -e /proc/sys/fs/binfmt_misc/qemu-aarch64 ]]; then
  if [[ ! -e /proc/sys/fs/binfmt_misc/register ]]; then
    mount -t binfmt_misc binfmt_misc /proc/sys/fs/binfmt_misc
  fi
  # qemu-user-static's own entry (its install registers it where it can).
  cat /usr/lib/binfmt.d/qemu-aarch64.conf >/proc/sys/fs/binfmt_misc/register
  echo "build-arm64: registered qemu-aarch64 with binfmt_misc"
fi
export QEMU_LD_PREFIX="$sysroot"
# Fast DDS's UDP transport does not work under qemu 7.2 (Debian 12's): qemu
# refuses setsockopt IP_MULTICAST_IF (ENOPROTOOPT), the transport opens no
# output channel and nothing is discovered, even through a discovery server.
# Between emulated processes the services use the shipped profile file with
# shared memory instead of UDP (AFEIS_PROFILES, the services' default profile file);
# on a real arm64 computer the shipped file (UDP) applies.
if [[ $tests != none ]]; then
  mkdir -p "$out"
  sed '/<userTransports>/,/<\/userTransports>/{s/afeis\.udp/afeis.shm/}' "$root/deploy/afeis-profiles.xml" \
    >"$out/afeis-profiles-emulated.xml"
  if cmp -s "$root/deploy/afeis-profiles.xml" "$out/afeis-profiles-emulated.xml"; then
    echo "build-arm64: deploy/afeis-profiles.xml: no afeis.udp in userTransports to replace" >&2
    exit 1
  fi
  export AFEIS_PROFILES="$out/afeis-profiles-emulated.xml"
fi

# The build tree is build-arm64 itself, so the program is build-arm64/app/afeis.
build_args=()
case $targets in
  vehicle) build_args=(--target vehicle_tests) ;;
  ci) build_args=(--target vehicle_ci_tests) ;;
esac
launcher=()
if command -v ccache >/dev/null 2>&1; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
cmake -S "$root" -B "$out" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_TOOLCHAIN_FILE="$root/deploy/toolchain-arm64.cmake" -DAFEIS_ARM64_SYSROOT="$sysroot" \
  -DAFEIS_BENCH="$([[ $targets == all ]] && echo ON || echo OFF)" -DCMAKE_SKIP_PACKAGE_ALL_DEPENDENCY=ON \
  "${launcher[@]}"
cmake --build "$out" -j "$jobs" "${build_args[@]}"
echo "build-arm64: built $out/app/afeis"

case $tests in
  ci) ctest --test-dir "$out" --output-on-failure -j2 -L vehicle_ci ;;
  vehicle) ctest --test-dir "$out" --output-on-failure -j2 -L vehicle ;;
  all) ctest --test-dir "$out" --output-on-failure -j2 -L 'unit|vehicle' ;;
  none) ;;
esac

# The package of the program built above and the files (the package target
# does not build every target first here: CMAKE_SKIP_PACKAGE_ALL_DEPENDENCY).
if [[ $package == 1 ]]; then
  cmake --build "$out" --target package
  deb=$(ls -t "$out"/afeis_*_arm64.deb | head -n 1)
  echo "build-arm64: $deb; Depends: $(dpkg-deb --field "$deb" Depends)"
fi
