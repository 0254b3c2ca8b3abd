#!/usr/bin/env bash
# Prints this folder's tables (table.py) and redraws clock_curves.png (curves.py) from the committed files.
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
PY="${BIN:-.venv/bin}/python"
"$PY" "$HERE/table.py"
echo; "$PY" "$HERE/curves.py" && echo "wrote $HERE/clock_curves.png"
