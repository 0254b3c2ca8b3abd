#!/usr/bin/env bash
# Rewrites docs/reproduction.md and its figures (the sweep report: a row per run, the paper's claims, the curves)
# from this folder's committed run files (data/ is a sweep folder holding only what `gaitref sweep report` reads:
# sweep.toml and each run's progress.csv, walking.json, final_eval.json and config.json; no policies, so no
# filmstrips), then prints the table of the policies in `gaitref play`'s physics (play/*.json).
# FOLDER [OUT]: another results folder laid out the same way, its report written to OUT
# (../2026-12-22-paper-preset/redraw.sh gives its own folder for both).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../../.." && pwd)
FOLDER=$(cd "${1:-$HERE}" && pwd)
OUT="${2:-$ROOT/docs}"
BIN="${BIN:-$ROOT/.venv/bin}"
"$BIN/gaitref" sweep report "$FOLDER/data" --out "$OUT" --no-filmstrips
"$BIN/python" "$HERE/play_table.py" "$FOLDER"
