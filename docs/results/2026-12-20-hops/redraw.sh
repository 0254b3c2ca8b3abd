#!/usr/bin/env bash
# Prints this folder's tables from the committed files (the drift folder's redraw.sh, run on this folder) and
# redraws g1_hops_curves.png.
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
bash "$HERE/../2026-12-20-drift/redraw.sh" "$HERE"
echo; "${BIN:-.venv/bin}/python" "$HERE/curves.py" && echo "wrote $HERE/g1_hops_curves.png"
