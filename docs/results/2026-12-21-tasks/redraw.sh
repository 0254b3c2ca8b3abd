#!/usr/bin/env bash
# Prints a folder's tables from the committed files (../2026-12-21-targets/walks.py: first, stable and held
# walks; ../2026-12-21-clock/table.py: evaluated vx at equal samples) and redraws its tasks_curves.png
# (curves.py). FOLDER: this one unless given (../2026-12-21-late/redraw.sh gives its own).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
FOLDER=$(cd "${1:-$HERE}" && pwd)
PY="${BIN:-.venv/bin}/python"
"$PY" "$HERE/../2026-12-21-targets/walks.py" "$FOLDER"
echo; "$PY" "$HERE/../2026-12-21-clock/table.py" "$FOLDER" | sed '/^$/,$d'
echo; "$PY" "$HERE/curves.py" "$FOLDER" && echo "wrote $FOLDER/tasks_curves.png"
