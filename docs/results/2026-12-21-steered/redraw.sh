#!/usr/bin/env bash
# Prints this folder's tables from the committed files: the runs (../2026-12-21-clock/table.py on this folder) and
# the start-rate maps and evaluations of bench/steered_start.py (starts.py).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
PY="${BIN:-.venv/bin}/python"
"$PY" "$HERE/../2026-12-21-clock/table.py" "$HERE" | sed '/^$/,$d'
echo; "$PY" "$HERE/starts.py"
