#!/bin/sh
# tools/tether_soak.sh [--plain] [N] [SEED] — the tether's ABORT soak
# (docs/tether.md): the two-host test on the 20 % loss / 200 ms link, then N
# more ABORTs (default 200) to the idle vehicle, each asserted under 1 s;
# prints their p50, p90 and maximum. Runs the secure sets, as ctest does;
# --plain runs deploy/vehicle.yaml and deploy/topside.yaml instead, for
# comparison. Needs root and a build in build/. About 45 s plus 0.4 s an
# ABORT.
set -eu
cd "$(dirname "$0")/.."
if [ "${1:-}" = "--plain" ]; then
  export AFEIS_TETHER_PLAIN=1
  shift
fi
AFEIS_TETHER_ABORTS="${1:-200}" AFEIS_TETHER_SEED="${2:-14}" \
  build/tests/tether/tether_test --gtest_filter='TetherTest.TwentyPercent*'
