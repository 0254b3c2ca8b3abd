#!/usr/bin/env bash
# The third humanoid, onboarded with `gaitref robot init` alone, then the usual chain (2-core AMD EPYC, alone).
#   bash docs/results/2026-12-18-robots/alexander.sh [RUNS_DIR]     (about 35 minutes)
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
RUNS=${1:-runs/alexander}
BIN=${BIN:-.venv/bin}
mkdir -p "$RUNS"
URDF=$("$BIN/python" -c "from gaitref.robot import example_robot_data_dir as d; print(d())")/alexander_description/urdf/alexander_v1.lowerBodyOnly.urdf
"$BIN/gaitref" robot init "$URDF" --out "$HERE/alexander.toml" --force | tee "$HERE/alexander_init.txt"
"$BIN/gaitref" robot check "$HERE/alexander.toml" --json "$HERE/alexander_check_robot.json" | tee "$HERE/alexander_check_robot.txt"
"$BIN/gaitref" make --robot "$HERE/alexander.toml" --vx 0.3 --out "$RUNS/ref_vx0.3.npz"
"$BIN/gaitref" check "$RUNS/ref_vx0.3.npz" --robot "$HERE/alexander.toml" --json "$HERE/alexander_check.json" --plot "$HERE/alexander_check.png" || [ $? -eq 3 ]
rm -rf "$RUNS/run"
"$BIN/gaitref" train "$RUNS/ref_vx0.3.npz" --robot "$HERE/alexander.toml" --target 0.3,0,0 --until-walks --minutes 30 --iterations 5000 --out "$RUNS/run" | tee "$HERE/alexander_train.txt"
cp "$RUNS/run/progress.csv" "$HERE/alexander_progress.csv"
cp "$RUNS/run/walking.json" "$HERE/alexander_walking.json"
"$BIN/gaitref" eval "$RUNS/run" --seconds 20 --json "$HERE/alexander_eval.json" --video "$RUNS/alexander.mp4" --frame "$HERE/alexander_frame.png" || [ $? -eq 3 ]
"$BIN/gaitref" play "$RUNS/run" --seconds 20 --no-viewer --json "$HERE/alexander_play.json" || [ $? -eq 3 ]
"$BIN/gaitref" plot-run "$RUNS/run" --out "$HERE/alexander_curves.png"
