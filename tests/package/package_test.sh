#!/usr/bin/env bash
# The Debian package on a clean Debian 12 (docs/deploy.md, "The package
# test"): makes the .deb of this build with cpack, installs it with apt into
# a clean root made by mmdebstrap from this machine's apt sources (so the
# declared dependencies are what brings the libraries), runs `afeis demo
# --headless` and `afeis security init` from the installed files only (no
# source tree in the root), and checks the installed units with the root's
# own `systemd-analyze verify`. Needs root (chroot, mounts, namespaces).
#
# The clean root is slow to make (minutes: downloads). It is cached, keyed by
# what makes it: the suite, the variant, the apt sources, and the package's
# declared Depends. A cold run makes it by installing the .deb with apt into
# a fresh mmdebstrap root and purging the package again (the root keeps what
# apt brought for those declarations, and nothing else); a warm run installs
# the .deb with apt into a copy-on-write view of it, offline: a dependency
# that the declarations would not bring is missing there, and apt fails. A
# change to the Depends is a new key, so a cold run.
#
# Usage: package_test.sh SOURCE_DIR BUILD_DIR OUT_DIR
#   $AFEIS_PACKAGE_ROOT_CACHE: where the cached root lives (default
#   $XDG_CACHE_HOME/afeis/package-roots, else ~/.cache/afeis/package-roots:
#   outside the build tree, so that a fresh clone's build, as in CI, finds it)
set -euo pipefail

if [[ $# -ne 3 ]]; then
  echo "usage: package_test.sh SOURCE_DIR BUILD_DIR OUT_DIR (ctest -R package_test runs it)" >&2
  exit 2
fi
[[ -f $2/CPackConfig.cmake ]] || { echo "package_test: $2: no CPackConfig.cmake (not a configured build tree)" >&2; exit 2; }
source=$(readlink -f "$1")
build=$(readlink -f "$2")
out=$(readlink -m "$3")
cache=${AFEIS_PACKAGE_ROOT_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/afeis/package-roots}
suite=bookworm
variant=apt
# systemd only for systemd-analyze verify (sysinit.target and the rest the
# units are verified against); not a dependency of afeis.
test_tools=systemd

t0=$SECONDS
say() { echo "package_test: [$((SECONDS - t0)) s] $*"; }
fail() { echo "package_test: FAILED: $*" >&2; exit 1; }

[[ $(id -u) -eq 0 ]] || fail "needs root (chroot, mounts): run as root"
for tool in cpack mmdebstrap dpkg-deb unshare ip sha256sum flock; do
  command -v "$tool" >/dev/null || fail "$tool is missing: run bash deploy/install-deps.sh"
done

# 1. The package, as `cmake --build BUILD --target package` makes it.
rm -rf "$out/deb"
mkdir -p "$out/deb"
say "cpack"
cpack --config "$build/CPackConfig.cmake" -B "$out/deb" >"$out/cpack.log" 2>&1 ||
  { cat "$out/cpack.log" >&2; fail "cpack failed (above)"; }
arch=$(dpkg --print-architecture)
version=$(sed -n 's/^set(CPACK_PACKAGE_VERSION "\(.*\)")$/\1/p' "$build/CPackConfig.cmake")
deb="$out/deb/afeis_${version}_${arch}.deb"
[[ -f $deb ]] || fail "no $deb (Debian's file name) among: $(ls "$out/deb")"
depends=$(dpkg-deb -f "$deb" Pre-Depends Depends)
for want in libfastrtps libopencv-core libyaml-cpp openssl adduser fastdds-tools; do
  grep -q "$want" <<<"$depends" || fail "$deb: Depends does not name $want: $depends"
done
conffiles=$(dpkg-deb --ctrl-tarfile "$deb" | tar -xO ./conffiles 2>/dev/null || true)
for want in /etc/afeis/afeis-profiles.xml /etc/afeis/config/interpreter.yaml /etc/afeis/vehicles/vehicle-1.yaml; do
  grep -qx "$want" <<<"$conffiles" || fail "$deb: $want is not a conffile (conffiles: $conffiles)"
done
say "$(basename "$deb"): $(stat -c %s "$deb") bytes"

# 2. The clean root: this machine's apt sources, cached by key.
sources=()
for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list /etc/apt/sources.list.d/*.sources; do
  [[ -s $f ]] && sources+=("$f")
done
[[ ${#sources[@]} -gt 0 ]] || fail "no apt sources in /etc/apt"
key=$( { echo "$suite $variant $test_tools"; cat "${sources[@]}"; dpkg-deb -f "$deb" Pre-Depends Depends; } |
  sha256sum | cut -c1-16)
root="$cache/root-$key"
# Made and pruned under an exclusive lock, used under a shared one (another
# build's test may be using a root as its lower layer).
mkdir -p "$cache"
exec 9>"$cache/.lock"
flock -x 9
if [[ -d $root ]]; then
  say "warm: the cached root $root"
else
  say "cold: making the clean root (mmdebstrap $suite, variant $variant) and installing the package's dependencies"
  rm -rf "$cache"/root-* "$root.tmp"   # one root at a time: about 850 MB
  mmdebstrap --variant="$variant" --include="$test_tools" --quiet \
    --customize-hook="copy-in '$deb' /tmp" \
    --customize-hook="chroot \"\$1\" sh -c 'DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends /tmp/$(basename "$deb")'" \
    --customize-hook="chroot \"\$1\" sh -c 'dpkg --purge afeis && deluser --system --quiet afeis && rm -f /tmp/*.deb'" \
    "$suite" "$root.tmp" "${sources[@]}" >"$out/mmdebstrap.log" 2>&1 ||
    { tail -40 "$out/mmdebstrap.log" >&2; fail "mmdebstrap failed (above; $out/mmdebstrap.log)"; }
  mv "$root.tmp" "$root"
  say "cold: root made"
fi
flock -s 9

# 3. In private mount, network and pid namespaces (in_root.sh): every
# process and mount gone when it ends, failed or not.
here=$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")
ROOT="$root" DEB="$deb" BUILD="$build" SOURCE="$source" \
  unshare --mount --net --pid --fork --kill-child bash "$here/in_root.sh" || fail "in the clean root (above)"
say "passed"
