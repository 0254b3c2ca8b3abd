#!/usr/bin/env bash
# The G1's stable walk at 0.4 m/s (issue 27; docs/robots.md, docs/results/2026-12-20-hops/): the reference, then
# 15 minutes of training with the settings that walked stably on seeds 1, 2 and 3 on a 2-core CPU. None of them is
# a preset: the G1 with its pelvis 2.5 cm lower (g1_bent.toml), a fixed imitation weight of 0.5, PPO's KL target
# 0.05, a ceiling on the exploration noise falling to 0.05 over 1.5-3 M samples, and the reward file with the
# gait-cycle velocity terms, feet_slip -4, the hops term and a fall penalty of -10.
# Usage: bash examples/g1_walk.sh [OUT_DIR] [SEED]
set -euo pipefail
out="${1:-out/g1_walk}"
seed="${2:-1}"
here="$(cd "$(dirname "$0")/.." && pwd)"
spec="$here/docs/results/2026-12-20-g1/g1_bent.toml"
mkdir -p "$out"
"${GAITREF:-gaitref}" make --robot "$spec" --vx 0.4 --out "$out/g1_bent_vx0.4.npz"
"${GAITREF:-gaitref}" train "$out/g1_bent_vx0.4.npz" --robot "$spec" --target 0.4,0,0 --weights dm0.5 \
  --rewards "$here/docs/results/2026-12-20-hops/stance_fell10_slip4_fine_cycle_hops.toml" --desired-kl 0.05 \
  --noise-final 0.05 --noise-decay 1500000,3000000 --minutes 15 --until-walks --seed "$seed" --out "$out/run_seed$seed"
