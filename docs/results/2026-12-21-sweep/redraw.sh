#!/usr/bin/env bash
# Rewrites docs/reproduction.md and its figures (the sweep report: a row per run, the paper's claims, the curves)
# from this folder's committed run files (data/ is a sweep folder holding only what `gaitref sweep report` reads:
# sweep.toml and each run's progress.csv, walking.json, final_eval.json and config.json; no policies, so no
# filmstrips), then prints the table of the policies in `gaitref play`'s physics (play/*.json).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../../.." && pwd)
BIN="${BIN:-$ROOT/.venv/bin}"
"$BIN/gaitref" sweep report "$HERE/data" --out "$ROOT/docs" --no-filmstrips
"$BIN/python" "$HERE/play_table.py" "$HERE"
