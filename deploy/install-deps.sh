#!/usr/bin/env bash
# Installs the Debian 12 packages needed to build and test AFEIS, then the
# npm packages of the MAVLink and MCAP test peers and of the browser tests.
# Idempotent: asks apt only for what is missing, runs npm only when
# node_modules is missing or older than the lock file, and does nothing when
# all is there.
# Usage (as root): bash deploy/install-deps.sh
set -euo pipefail

# One list; add a group with a comment rather than a second install step.
PACKAGES=(
  # Toolchain and build tools.
  build-essential cmake ninja-build git pkg-config
  # Tests and benchmarks.
  libgtest-dev libgmock-dev libbenchmark-dev
  # clang with libFuzzer and the sanitizer runtimes (fuzz build).
  clang libclang-rt-14-dev
  # Recognition: images, video, linear algebra; configuration files.
  libopencv-dev libeigen3-dev libyaml-cpp-dev
  # Camera streams through GStreamer: RTP/UDP, H.264 (BlueROV2), test sources.
  gstreamer1.0-plugins-base gstreamer1.0-plugins-good gstreamer1.0-plugins-bad gstreamer1.0-libav
  # The BlueROV2 sender of the camera tests: gst-launch-1.0, and x264enc (ugly).
  gstreamer1.0-tools gstreamer1.0-plugins-ugly
  # DDS: Fast DDS 2.9, its IDL generator and tools (discovery server).
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  # Cyclone DDS 0.10 and its idlc: the C vehicle of the interop test (tests/peers/).
  cyclonedds-dev cyclonedds-tools
  # OpenSSL's libcrypto: SHA-256 for MAVLink message signing (afeis_mavlink),
  # and TLS for the web console's HTTPS; the openssl command makes the DDS
  # Security material (afeis security, deploy/security/afeis-security.sh).
  libssl-dev openssl
  # cpp-httplib: the web console's HTTP(S) server (services/console).
  libcpp-httplib-dev
  # ip (network namespaces) and unshare: the two-host tether tests (tests/tether/)
  # and the full-disk tests (a tmpfs in a private mount namespace).
  iproute2 util-linux
  # The package test (tests/package/): mmdebstrap makes a clean Debian root
  # for the .deb (cpack's dpkg-shlibdeps comes with build-essential's dpkg-dev).
  mmdebstrap
  # zstd and LZ4 for the chunks of afeis record's MCAP files (afeis_recording).
  libzstd-dev liblz4-dev
  # Node.js for the MAVLink test peers on node-mavlink (tests/peers/mavlink/),
  # the MCAP readers of the recording test (tests/peers/mcap/) and the browser
  # tests (tests/browser/).
  nodejs
  # The browser of the web console's tests (tests/browser/): playwright-core
  # drives it at /usr/bin/chromium and downloads no browser of its own.
  chromium
  # The X server of afeis collect's window test (tests/app/collect_cli_test.cpp):
  # Xvfb, a display in memory.
  xvfb
  # TLS roots for git and apt over https.
  ca-certificates
)

if [[ ${EUID:-$(id -u)} -ne 0 ]]; then
  echo "install-deps: must run as root (try: sudo bash $0)" >&2
  exit 1
fi

# True when package $1 is fully installed.
is_installed() {
  [[ "$(dpkg-query -W -f='${Status}' "$1" 2>/dev/null || true)" == "install ok installed" ]]
}

# npm comes with some Node.js builds (NodeSource's) and not with Debian's,
# which packages it apart: ask for it only when the command is absent.
if ! command -v npm >/dev/null 2>&1; then
  PACKAGES+=(npm)
fi

missing=()
for pkg in "${PACKAGES[@]}"; do
  is_installed "$pkg" || missing+=("$pkg")
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#PACKAGES[@]} packages already installed"
else
  echo "install-deps: missing: ${missing[*]}"
  echo "install-deps: apt-get update"
  apt-get update
  echo "install-deps: apt-get install ${missing[*]}"
  DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${missing[@]}"
fi

# An npm package folder's packages, exactly as pinned in its package-lock.json.
# npm writes node_modules/.package-lock.json on each install: when it is older
# than the lock file, the lock changed since. Run as the owner of the folder,
# so that a checkout stays its user's after `sudo bash deploy/install-deps.sh`.
npm_ci() {
  local dir=$1 owner
  if [[ -f $dir/node_modules/.package-lock.json && ! $dir/package-lock.json -nt $dir/node_modules/.package-lock.json ]]; then
    echo "install-deps: ${dir}/node_modules is up to date"
    return
  fi
  owner=$(stat -c %U "$dir")
  echo "install-deps: npm ci in ${dir} (as ${owner})"
  if [[ $owner == "$(id -un)" ]]; then
    (cd "$dir" && npm ci --no-audit --no-fund)
  else
    (cd "$dir" && runuser -u "$owner" -- npm ci --no-audit --no-fund)
  fi
}

root="$(cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/.." && pwd)"
npm_ci "$root/tests/peers/mavlink"   # node-mavlink (tests/peers/mavlink/README.md)
npm_ci "$root/tests/peers/mcap"      # @mcap/core, @foxglove/omgidl-serialization (tests/peers/mcap/README.md)
npm_ci "$root/tests/browser"         # playwright-core (tests/browser/README.md)
echo "install-deps: done"
