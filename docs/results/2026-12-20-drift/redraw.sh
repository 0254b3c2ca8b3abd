#!/usr/bin/env bash
# Prints a results folder's tables from its committed files (this folder's, or FOLDER's: bash redraw.sh [FOLDER]):
# the first and stable walks, the first fall-free and last evaluations of each run (runs_table.py of
# 2026-12-18-robots), and each run's last policy in the training physics (bench_learning's 20 s evaluation,
# 16 robots) beside play's physics (gaitref play, 1 robot, 20 s; and gaitref eval --sim-to-sim, 16 robots, 20 s).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
FOLDER=$(cd "${1:-$HERE}" && pwd)
PY="${BIN:-.venv/bin}/python"
"$PY" "$HERE/../2026-12-18-robots/runs_table.py" "$FOLDER"
echo
"$PY" "$HERE/physics_table.py" "$FOLDER"
