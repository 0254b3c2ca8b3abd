#!/usr/bin/env bash
# Rewrites this folder's reproduction.md and its figures (the sweep report of examples/paper_preset_grid.toml: a
# row per run, the paper's claims as measured here, the curves) from the committed run files under data/, then
# prints the table of the final policies in `gaitref play`'s physics (play/*.json): ../2026-12-21-sweep/redraw.sh
# on this folder, writing here.
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
bash "$HERE/../2026-12-21-sweep/redraw.sh" "$HERE" "$HERE"
