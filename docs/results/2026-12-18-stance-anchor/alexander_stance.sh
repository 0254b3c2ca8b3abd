#!/usr/bin/env bash
# Alexander (the third humanoid) trained with the stance rewards and the left/right mirror (2-core AMD EPYC,
# alone, 2026-12-18). The spec and the reference are those of ../2026-12-18-robots/alexander.sh (run it first
# for RUNS_DIR/ref_vx0.3.npz; the spec it writes is unedited robot init output).
#   bash docs/results/2026-12-18-stance-anchor/alexander_stance.sh [RUNS_DIR]     (about 25 minutes)
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
RUNS=${1:-runs/alexander}
BIN=${BIN:-.venv/bin}
SPEC="$HERE/../2026-12-18-robots/alexander.toml"
rm -rf "$RUNS/run_slip_sym"
"$BIN/gaitref" train "$RUNS/ref_vx0.3.npz" --robot "$SPEC" --target 0.3,0,0 --until-walks --minutes 30 \
  --iterations 5000 --rewards examples/stance_and_speed.toml --symmetry --out "$RUNS/run_slip_sym" \
  | tee "$HERE/alexander_stance_sym_train.txt"
cp "$RUNS/run_slip_sym/progress.csv" "$HERE/alexander_stance_sym_progress.csv"
cp "$RUNS/run_slip_sym/walking.json" "$HERE/alexander_stance_sym_walking.json"
"$BIN/gaitref" eval "$RUNS/run_slip_sym" --seconds 20 --json "$HERE/alexander_stance_sym_eval.json" \
  --video "$RUNS/alexander_stance_sym.mp4" --frame "$HERE/alexander_stance_sym_frame.png" || [ $? -eq 3 ]
"$BIN/gaitref" play "$RUNS/run_slip_sym" --seconds 20 --no-viewer --json "$HERE/alexander_stance_sym_play.json" \
  || [ $? -eq 3 ]
"$BIN/gaitref" plot-run "$RUNS/run_slip_sym" --out "$HERE/alexander_stance_sym_curves.png"
