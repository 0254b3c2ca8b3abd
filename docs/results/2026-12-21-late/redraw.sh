#!/usr/bin/env bash
# Prints this folder's tables and redraws tasks_curves.png (../2026-12-21-tasks/redraw.sh on this folder) and,
# for each command-box run under box*/, prints its map's gains and redraws its three figures from its JSON
# (bench/bench_box.py --redraw).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../../.." && pwd)
export BIN="${BIN:-$ROOT/.venv/bin}"
bash "$HERE/../2026-12-21-tasks/redraw.sh" "$HERE"
for j in "$HERE"/box*/box.json; do
    echo; (cd "$ROOT" && "$BIN/python" bench/bench_box.py --redraw "$j" --plot-dir "$(dirname "$j")")
done
