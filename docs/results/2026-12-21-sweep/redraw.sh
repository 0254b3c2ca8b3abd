#!/usr/bin/env bash
# Rewrites this folder's reproduction.md and its figures (the sweep report: a row per run, the paper's claims, the
# curves; docs/reproduction.md until 2026-12-23, now ../2026-12-23-ceiling/redraw_report.sh's) from this folder's
# committed run files (data/ is a sweep folder holding only what `gaitref sweep report` reads:
# sweep.toml and each run's progress.csv, walking.json, final_eval.json and config.json; no policies, so no
# filmstrips), then prints the table of the policies in `gaitref play`'s physics (play/*.json).
# FOLDER [OUT]: another results folder laid out the same way, its report written to OUT (default: FOLDER;
# ../2026-12-23-ceiling/redraw_report.sh writes docs/).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../../.." && pwd)
FOLDER=$(cd "${1:-$HERE}" && pwd)
OUT="${2:-$FOLDER}"
BIN="${BIN:-$ROOT/.venv/bin}"
"$BIN/gaitref" sweep report "$FOLDER/data" --out "$OUT" --no-filmstrips
"$BIN/python" "$HERE/play_table.py" "$FOLDER"
