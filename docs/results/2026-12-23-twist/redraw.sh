#!/usr/bin/env bash
# Prints this folder's command-box tables from the committed JSON files (../2026-12-23-box/compare.py: these runs
# and their earlier checkpoints beside the 2026-12-21 baseline, box_cycle and box_ceil; then the turn split of
# bench/box_turn.py) and redraws each run's three figures (bench/bench_box.py --redraw).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../../.." && pwd)
BIN="${BIN:-$ROOT/.venv/bin}"
BOX="$HERE/../2026-12-23-box"
cd "$ROOT"
"$BIN/python" "$BOX/compare.py" "baseline (2026-12-21)=docs/results/2026-12-21-late/box/box.json" \
    "box_cycle (seed 1)=$BOX/box_cycle/box.json" "box_ceil (seed 1)=$HERE/../2026-12-23-ceiling/box_ceil/box.json" \
    "box_twist at 6.2 M=$HERE/box_twist/box_at250.json" "box_twist at 8.6 M=$HERE/box_twist/box_at350.json" \
    "**box_twist** (seed 1)=$HERE/box_twist/box.json" \
    "box_twist_cycle at 6.2 M=$HERE/box_twist_cycle/box_at250.json" \
    "box_twist_cycle at 8.6 M=$HERE/box_twist_cycle/box_at350.json" \
    "**box_twist_cycle** (seed 1)=$HERE/box_twist_cycle/box.json" \
    "box_twist_cycle seed 2 at 6.2 M=$HERE/box_twist_cycle_s2/box_at250.json" \
    "box_twist_cycle seed 2 at 8.6 M=$HERE/box_twist_cycle_s2/box_at350.json" \
    "**box_twist_cycle seed 2**=$HERE/box_twist_cycle_s2/box.json"
echo; "$BIN/python" "$BOX/compare.py" --turn "box_ceil=$HERE/box_ceil/box_turn.json" \
    "box_twist=$HERE/box_twist/box_turn.json" "box_twist_cycle=$HERE/box_twist_cycle/box_turn.json" \
    "box_twist_cycle seed 2=$HERE/box_twist_cycle_s2/box_turn.json"
for j in "$HERE"/box_twist*/box.json; do
    echo; "$BIN/python" bench/bench_box.py --redraw "$j" --plot-dir "$(dirname "$j")"
done
