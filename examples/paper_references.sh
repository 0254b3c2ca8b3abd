#!/usr/bin/env bash
# The paper's three casual references on MOS (section "Gait References"), one command each,
# plus a G1 reference. Usage: bash examples/paper_references.sh [OUT_DIR]
set -euo pipefail
out="${1:-out}"
mkdir -p "$out"
"${GAITREF:-gaitref}" make --vx -0.4 --out "$out/ref_vx-0.4.npz"
"${GAITREF:-gaitref}" make --vx 0.15 --out "$out/ref_vx0.15.npz"
"${GAITREF:-gaitref}" make --vx 0.4  --out "$out/ref_vx0.4.npz"
"${GAITREF:-gaitref}" make --robot g1 --vx 0.4 --out "$out/g1_vx0.4.npz"
for f in "$out"/ref_vx*.npz "$out"/g1_vx0.4.npz; do
  "${GAITREF:-gaitref}" plot "$f" --out "${f%.npz}.png"
done
