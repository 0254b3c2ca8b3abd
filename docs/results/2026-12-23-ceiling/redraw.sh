#!/usr/bin/env bash
# Prints this folder's tables from the committed files and redraws its figures: task 2.2's walks (first, stable
# and held; evaluated vx at equal samples; tasks_curves.png: ../2026-12-21-tasks/redraw.sh on this folder), the
# speeds with and without the noise (gap_curves.py, gap_curves.png), and the command box with the ceiling beside the
# 2026-12-21 baseline and ../2026-12-23-box/'s box_cycle, each also sampled with its noise
# (../2026-12-23-box/compare.py), its turn split, and box_ceil's three figures (bench/bench_box.py --redraw).
# docs/reproduction.md: redraw_report.sh.
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../../.." && pwd)
export BIN="${BIN:-$ROOT/.venv/bin}"
bash "$HERE/../2026-12-21-tasks/redraw.sh" "$HERE"
echo; "$BIN/python" "$HERE/gap_curves.py"
BOX="$HERE/../2026-12-23-box"
cd "$ROOT"
echo; "$BIN/python" "$BOX/compare.py" "baseline (2026-12-21)=docs/results/2026-12-21-late/box/box.json" \
    "box_cycle=$BOX/box_cycle/box.json" "box_cycle sampled with its noise=$BOX/box_cycle/box_noisy.json" \
    "box_ceil=$HERE/box_ceil/box.json" "box_ceil sampled with its noise=$HERE/box_ceil/box_noisy.json"
echo; "$BIN/python" "$BOX/compare.py" --turn "box_cycle=$BOX/box_cycle/box_turn.json" \
    "box_cycle=$BOX/box_cycle/box_turn_noisy.json" "box_ceil=$HERE/box_ceil/box_turn.json" \
    "box_ceil=$HERE/box_ceil/box_turn_noisy.json"
echo; "$BIN/python" bench/bench_box.py --redraw "$HERE/box_ceil/box.json" --plot-dir "$HERE/box_ceil"
