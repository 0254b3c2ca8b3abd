#!/usr/bin/env bash
# Prints the table of this folder's runs (first and stable walk, first fall-free and last evaluation) from the
# committed progress.csv / walking.json pairs. The frame was drawn by `gaitref eval --frame` (alexander_stance.sh).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
"${BIN:-.venv/bin}/python" "$HERE/../2026-12-18-robots/runs_table.py" "$HERE"
