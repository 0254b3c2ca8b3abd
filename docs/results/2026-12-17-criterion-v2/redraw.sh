#!/usr/bin/env bash
# Redraws curves_task1.1.png from the committed progress.csv / walking.json of the three runs.
# Run from the repository root with the environment active (. .venv/bin/activate).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
gaitref plot-run "$here/runs/seed1" "$here/runs/seed2" "$here/runs/seed3" --out "$here/curves_task1.1.png"
