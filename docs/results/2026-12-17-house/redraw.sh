#!/usr/bin/env bash
# Redraws this folder's figures: the learning curves from the committed progress.csv / walking.json of both
# runs, and the check figure from the reference `gaitref make --vx 0.4` makes (deterministic).
# Run from the repository root with the environment active (. .venv/bin/activate).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
gaitref plot-run "$here/runs/after" "$here/runs/before_bcda5ab" --out "$here/curves_task1.1_s1.png"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
gaitref make --vx 0.4 --out "$tmp/ref_vx0.4.npz"
gaitref check "$tmp/ref_vx0.4.npz" --json "$here/check_vx0.4.json" --plot "$here/check_vx0.4.png"
