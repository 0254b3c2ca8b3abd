#!/usr/bin/env bash
# Prints this folder's tables from the committed files (the runs: ../2026-12-21-clock/table.py; the start-rate
# maps and evaluations: ../2026-12-21-steered/starts.py; the armature's share: armature.py) and redraws
# toward_curves.png (curves.py).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
PY="${BIN:-.venv/bin}/python"
"$PY" "$HERE/../2026-12-21-clock/table.py" "$HERE" | sed '/^$/,$d'
echo; "$PY" "$HERE/../2026-12-21-steered/starts.py" "$HERE"
echo; "$PY" "$HERE/armature.py"
echo; "$PY" "$HERE/curves.py" && echo "wrote $HERE/toward_curves.png"
