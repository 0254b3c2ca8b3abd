#!/usr/bin/env bash
# Prints this folder's tables from the committed files (../2026-12-21-targets/walks.py: first, stable and held
# walks; ../2026-12-21-clock/table.py: evaluated vx at equal samples) and redraws tasks_curves.png (curves.py).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
PY="${BIN:-.venv/bin}/python"
"$PY" "$HERE/../2026-12-21-targets/walks.py" "$HERE"
echo; "$PY" "$HERE/../2026-12-21-clock/table.py" "$HERE" | sed '/^$/,$d'
echo; "$PY" "$HERE/curves.py" && echo "wrote $HERE/tasks_curves.png"
