#!/usr/bin/env bash
# Redraws curves_task1.2.png from the committed progress.csv of the runs, and speed_deficit.json (step length
# and cadence of each final policy against the reference's) from their play_sim_to_sim.json.
# Run from the repository root with the environment active (. .venv/bin/activate).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
gaitref plot-run "$here"/runs/t12_given_s1 "$here"/runs/t12_rhythmI_s1 "$here"/runs/t12_rhythmI_nominal_s1 \
  "$here"/runs/t12_retime_s1 "$here"/runs/t12_soft_given_s1 "$here"/runs/t12_soft_retime_s1 \
  --out "$here/curves_task1.2.png"
python "$here/speed_deficit.py" "$here"/runs/* > "$here/speed_deficit.json"
