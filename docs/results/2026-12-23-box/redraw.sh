#!/usr/bin/env bash
# Prints this folder's command-box table (compare.py: these runs beside the 2026-12-21 baseline of
# ../2026-12-21-late/box/), the turn split of bench/box_turn.py and, for each run under box_*/, prints its map's gains and redraws its three figures
# from its JSON (bench/bench_box.py --redraw).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../../.." && pwd)
BIN="${BIN:-$ROOT/.venv/bin}"
cd "$ROOT"
"$BIN/python" "$HERE/compare.py" "baseline (2026-12-21)=docs/results/2026-12-21-late/box/box.json" \
    "box_cycle=$HERE/box_cycle/box.json" "box_sym=$HERE/box_sym/box.json"
echo; "$BIN/python" "$HERE/compare.py" --turn "box_cycle=$HERE/box_cycle/box_turn.json" "box_sym=$HERE/box_sym/box_turn.json"
for j in "$HERE"/box_*/box.json; do
    echo; "$BIN/python" bench/bench_box.py --redraw "$j" --plot-dir "$(dirname "$j")"
done
