#!/usr/bin/env bash
# tools/vehicle_footprint.sh [--camera frames|synthetic] [AFEIS] [SECONDS] [DOMAIN]
# What the vehicle-side services cost (docs/deploy.md, "What it costs"): the
# simulated vehicle, the interpreter and the recognizer at 640x480, 30 fps,
# paced in wall-clock time, on the synthetic diver's worked example, looped,
# on a private DDS domain. The recognizer's camera:
#   frames     (default) the worked example rendered once beforehand as
#              uncompressed BMP files and read back (folder:DIR): a camera
#              that costs about what a raw camera's frames cost (0.2 ms per
#              frame), so the figures are the recognizer's own;
#   synthetic  the synthetic camera (synthetic:SCRIPT), which renders every
#              frame in the recognizer's own process (3-5 ms each).
# After a 5 s warm-up it prints, for each service, its CPU time over SECONDS
# of wall time (its share of one core), its peak resident memory (VmHWM), its
# own memory (RssAnon) and its Pss. AFEIS defaults to build/app/afeis; an
# arm64 build runs under qemu through binfmt_misc (QEMU_LD_PREFIX naming its
# sysroot): then the CPU share is the emulator's and the memory qemu's, not
# the program's. SECONDS defaults to 30, DOMAIN to 87. Run from anywhere.
set -euo pipefail
cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/.."

camera=frames
if [[ ${1:-} == --camera ]]; then
  camera=${2:-}
  shift 2 || shift $#
fi
case $camera in
  frames|synthetic) ;;
  *) echo "vehicle_footprint: --camera '$camera': want frames or synthetic" >&2; exit 2 ;;
esac
afeis=${1:-build/app/afeis}
seconds=${2:-30}
domain=${3:-87}
if [[ ! -x $afeis ]]; then
  echo "vehicle_footprint: AFEIS '$afeis' is not an executable (build it, or name it as the first argument)" >&2
  exit 2
fi
if ! [[ $seconds =~ ^[1-9][0-9]*$ ]]; then
  echo "vehicle_footprint: SECONDS '$seconds': want a positive whole number" >&2
  exit 2
fi

work=$(mktemp -d)
launcher=""
cleanup() {
  if [[ -n $launcher ]]; then kill -INT "$launcher" 2>/dev/null && wait "$launcher" 2>/dev/null || true; fi
  rm -rf "$work"
}
trap cleanup EXIT

script=recognition/synth/scripts/paper_worked_example.script
camera_flags=""
if [[ $camera == frames ]]; then
  # The frames as deploy/config/recognizer.yaml's synthetic camera draws them
  # (its size, scene seed and frame rate: the defaults).
  "$afeis" synth video --script "$script" --out "$work/frames" --frames bmp >/dev/null
  camera_flags=", --camera, folder:$work/frames"
fi

# The vehicle set of deploy/vehicle.yaml with the simulated vehicle and the
# camera above, without the discovery server (one host: multicast).
cat >"$work/footprint.yaml" <<EOF
domain: $domain
services:
  - name: vehicle
    run: [vehicle, --config, deploy/config/vehicle-sim.yaml, --state-dir, $work/vehicle]
  - name: interpreter
    run: [interpreter, --config, deploy/config/interpreter.yaml, --state-dir, $work/interpreter]
    after: [vehicle]
  - name: recognizer
    run: [recognizer, --config, deploy/config/recognizer.yaml, --loop$camera_flags]
    after: [interpreter]
EOF

"$afeis" launch "$work/footprint.yaml" >"$work/log" 2>&1 &
launcher=$!

# pid_of NAME: the launcher's child whose command line has the subcommand NAME.
pid_of() {
  local pid
  for pid in $(pgrep -P "$launcher"); do
    if tr '\0' ' ' <"/proc/$pid/cmdline" 2>/dev/null | grep -qE "(^| )$1( |$)"; then
      echo "$pid"
      return
    fi
  done
}
# cpu_ticks PID: user + system time in clock ticks (fields 14 and 15 of stat).
cpu_ticks() {
  sed 's/^.*) //' "/proc/$1/stat" | awk '{print $12 + $13}'
}

sleep 5
services=(recognizer interpreter vehicle)
declare -A pid t0
for s in "${services[@]}"; do
  pid[$s]=$(pid_of "$s")
  if [[ -z ${pid[$s]} ]]; then
    echo "vehicle_footprint: the $s service is not running; the launcher's log:" >&2
    cat "$work/log" >&2
    exit 1
  fi
  t0[$s]=$(cpu_ticks "${pid[$s]}")
done
start=$(date +%s.%N)
sleep "$seconds"
wall=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN {print b - a}')
hz=$(getconf CLK_TCK)

# VmHWM counts the shared libraries' pages too (OpenCV, Fast DDS: file pages
# shared by the three processes); RssAnon is the service's own memory, Pss its
# proportional share of everything.
printf '%-12s %8s %10s %10s %10s\n' service "cpu %" "VmHWM MB" "RssAnon MB" "Pss MB"
for s in "${services[@]}"; do
  p=${pid[$s]}
  if [[ ! -d /proc/$p ]]; then
    echo "vehicle_footprint: the $s service exited during the run; the launcher's log:" >&2
    cat "$work/log" >&2
    exit 1
  fi
  t1=$(cpu_ticks "$p")
  awk -v s="$s" -v d="$((t1 - t0[$s]))" -v hz="$hz" -v wall="$wall" \
    '/^VmHWM:/ {hwm = $2} /^RssAnon:/ {anon = $2} /^Pss:/ {pss = $2}
     END {printf "%-12s %8.2f %10.1f %10.1f %10.1f\n", s, 100 * d / hz / wall, hwm / 1024, anon / 1024, pss / 1024}' \
    "/proc/$p/status" "/proc/$p/smaps_rollup"
done
echo "(${seconds} s of wall time after a 5 s warm-up; the recognizer at 30 fps, camera: $camera)"
