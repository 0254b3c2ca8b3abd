#!/usr/bin/env bash
# Rewrites docs/reproduction.md and its figures (the sweep report of examples/weighting_grid.toml: a row per run,
# the paper's claims as measured, the curves) from data/ (assembled by make_data.py: task 2.2's runs of this
# folder, tasks 1.2 and 2.3 from ../2026-12-21-sweep/), then prints the table of the final policies in `gaitref
# play`'s physics (play/*.json): ../2026-12-21-sweep/redraw.sh on this folder, writing docs/.
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../../.." && pwd)
bash "$HERE/../2026-12-21-sweep/redraw.sh" "$HERE" "$ROOT/docs"
