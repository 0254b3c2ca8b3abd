#!/usr/bin/env bash
# Rewrites this folder's reproduction.md and its figures (the sweep report of examples/paper_preset_grid.toml: a
# row per run, the paper's claims as measured here, the curves) from the committed run files under data/ (a sweep
# folder holding only what `gaitref sweep report` reads: sweep.toml and each run's progress.csv, walking.json,
# final_eval.json and config.json; no policies, so no filmstrips), then prints the table of the final policies in
# `gaitref play`'s physics (play/*.json).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../../.." && pwd)
BIN="${BIN:-$ROOT/.venv/bin}"
"$BIN/gaitref" sweep report "$HERE/data" --out "$HERE" --no-filmstrips
"$BIN/python" "$ROOT/docs/results/2026-12-21-sweep/play_table.py" "$HERE"
