#!/usr/bin/env bash
# Prints this folder's tables from the committed files: the first and stable walks, the first fall-free and last
# evaluations of each run (runs_table.py of 2026-12-18-robots), and each run's last policy in the training physics
# (bench_learning's 20 s evaluation, 16 robots) beside play's physics (gaitref play, 1 robot, 20 s; and
# gaitref eval --sim-to-sim, 16 robots, 20 s).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
PY="${BIN:-.venv/bin}/python"
"$PY" "$HERE/../2026-12-18-robots/runs_table.py" "$HERE"
echo
"$PY" "$HERE/physics_table.py" "$HERE"
