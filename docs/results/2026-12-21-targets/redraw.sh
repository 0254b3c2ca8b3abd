#!/usr/bin/env bash
# Prints this folder's tables from the committed files (walks.py: first, stable and held walks;
# ../2026-12-21-clock/table.py: the evaluated vx at equal samples and the clock's rate) and redraws
# targets_curves.png (curves.py).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
PY="${BIN:-.venv/bin}/python"
"$PY" "$HERE/walks.py" "$HERE"
echo; "$PY" "$HERE/../2026-12-21-clock/table.py" "$HERE" | sed '/^$/,$d'
echo; "$PY" "$HERE/curves.py" && echo "wrote $HERE/targets_curves.png"
