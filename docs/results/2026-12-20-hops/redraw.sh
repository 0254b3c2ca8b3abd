#!/usr/bin/env bash
# Prints this folder's tables from the committed files: the first and stable walks, the first fall-free and last
# evaluations of each run (runs_table.py of 2026-12-18-robots), and each run's last policy in the training physics
# beside play's physics (physics_table.py of 2026-12-20-drift).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
PY="${BIN:-.venv/bin}/python"
"$PY" "$HERE/../2026-12-18-robots/runs_table.py" "$HERE"
echo
"$PY" "$HERE/../2026-12-20-drift/physics_table.py" "$HERE"
echo; "$PY" "$HERE/curves.py" && echo "wrote $HERE/g1_hops_curves.png"
