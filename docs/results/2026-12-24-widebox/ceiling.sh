#!/usr/bin/env bash
# The command-box policies' forward speed ceiling in `play`'s physics (sim-to-sim, one robot, 20 s from the
# reference state): `gaitref play RUN --command VX,0,0` at vx* = 0.2 ... 0.6 for each run folder given, into
# ceiling/NAME_vxVX.json (the achieved vx, steps per second, double support, time at the servos' torque-speed
# envelope). Needs the run folders (not committed: runs/k11/NAME, runs/k12/NAME); redraw.sh prints the table.
# OUT=FOLDER writes the files there instead (../2026-12-24-reach/ceiling for that folder's runs).
#   bash docs/results/2026-12-24-widebox/ceiling.sh runs/k11/wide runs/k12/wideA_yaw ...
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../../.." && pwd)
BIN="${BIN:-$ROOT/.venv/bin}"
OUT="${OUT:-$HERE/ceiling}"
mkdir -p "$OUT"
for run in "$@"; do
    n=$(basename "$run")
    for vx in 0.2 0.3 0.4 0.5 0.6; do
        "$BIN/gaitref" play "$run" --command "$vx,0,0" --seconds 20 --no-viewer --json "$OUT/${n}_vx$vx.json" \
            > /dev/null
    done
done
