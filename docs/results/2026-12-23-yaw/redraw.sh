#!/usr/bin/env bash
# Prints this folder's command-box tables from the committed JSON files (../2026-12-23-box/compare.py: these runs
# and their earlier checkpoints beside the 2026-12-21 baseline and ../2026-12-23-twist/'s runs; then the turn split
# of bench/box_turn.py; then the map's sideways commands) and redraws each run's three figures (bench/bench_box.py --redraw).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../../.." && pwd)
BIN="${BIN:-$ROOT/.venv/bin}"
BOX="$HERE/../2026-12-23-box"
TW="$HERE/../2026-12-23-twist"
cd "$ROOT"
runs=()
for d in "$HERE"/box_*/; do
    n=$(basename "$d")
    runs+=("$n at 6.2 M=$d/box_at250.json" "$n at 8.6 M=$d/box_at350.json" "**$n**=$d/box.json")
done
"$BIN/python" "$BOX/compare.py" "baseline (2026-12-21)=docs/results/2026-12-21-late/box/box.json" \
    "box_twist (seed 1)=$TW/box_twist/box.json" "box_twist_cycle (seed 1)=$TW/box_twist_cycle/box.json" \
    "box_twist_cycle seed 2=$TW/box_twist_cycle_s2/box.json" "${runs[@]}"
turns=()
for d in "$HERE"/box_*/; do turns+=("$(basename "$d")=$d/box_turn.json"); done
echo; "$BIN/python" "$BOX/compare.py" --turn "box_twist=$TW/box_twist/box_turn.json" \
    "box_twist_cycle=$TW/box_twist_cycle/box_turn.json" "box_twist_cycle seed 2=$TW/box_twist_cycle_s2/box_turn.json" \
    "${turns[@]}"
lat=()
for d in "$HERE"/box_*/; do lat+=("$(basename "$d")=$d/box.json"); done
echo; "$BIN/python" "$BOX/compare.py" --lateral "baseline (2026-12-21)=docs/results/2026-12-21-late/box/box.json" \
    "box_twist=$TW/box_twist/box.json" "box_twist_cycle=$TW/box_twist_cycle/box.json" \
    "box_twist_cycle seed 2=$TW/box_twist_cycle_s2/box.json" "${lat[@]}"
for j in "$HERE"/box_*/box.json; do
    echo; "$BIN/python" bench/bench_box.py --redraw "$j" --plot-dir "$(dirname "$j")"
done
