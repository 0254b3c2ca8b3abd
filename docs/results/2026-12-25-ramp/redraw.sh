#!/usr/bin/env bash
# Prints this folder's tables from the committed files: the fall rates of the exported policies (and of ramp_s1's and
# ramp_s2's newest checkpoints) over 8 draws of the map beside the baselines of ../2026-12-25-step/ and
# ../2026-12-24-select/, the training's figures at fixed sample counts, where each newest map's speed is lost per
# command, and redraws each run's figures (bench/bench_box.py --redraw).
source "$(dirname "$0")/../redraw_env.sh"
S="$HERE/../2026-12-24-select"
W="$HERE/../2026-12-24-weight"
T="$HERE/../2026-12-25-step"
RUNS="fall25_s1 ramp_s1 ramp_s2 ep8_s1"
"$BIN/python" "$ROOT/docs/results/2026-12-24-corners/fall_rates.py" \
    "ada_s1 (box_yaw, -50) box choice 800=$S/ada_s1/selbox_fall_rate.json" \
    "selbox_s2 (box_yaw, -50) exported 750=$S/selbox_s2/box_fall_rate.json" \
    "fall10_s1 (-10) exported=$T/fall10_s1/box_fall_rate.json" \
    "fall10_s2 (-10) exported=$T/fall10_s2/box_fall_rate.json" \
    "fall25_s1 (-25) exported=$HERE/fall25_s1/box_fall_rate.json" \
    "ramp_s1 (-10 to -50) exported=$HERE/ramp_s1/box_fall_rate.json" \
    "ramp_s1 (-10 to -50) newest=$HERE/ramp_s1/newest_fall_rate.json" \
    "ramp_s2 (-10 to -50) exported=$HERE/ramp_s2/box_fall_rate.json" \
    "ramp_s2 (-10 to -50) newest=$HERE/ramp_s2/newest_fall_rate.json" \
    "ep8_s1 (-10, 8 s episodes) exported=$HERE/ep8_s1/box_fall_rate.json"
echo; "$BIN/python" "$W/by_samples.py" "$T/fall10_s1" "$HERE/ramp_s1" "$T/fall10_s2" "$HERE/ramp_s2" "$HERE/fall25_s1" \
    "$HERE/ep8_s1"
echo; "$BIN/python" "$T/by_command.py" "fall10_s1 newest=$T/fall10_s1/box.json" "fall10_s2 newest=$T/fall10_s2/box.json" \
    "fall25_s1 newest=$HERE/fall25_s1/box.json" "ramp_s1 newest=$HERE/ramp_s1/box.json" \
    "ramp_s2 newest=$HERE/ramp_s2/box.json" "ep8_s1 newest=$HERE/ep8_s1/box.json"
for r in $RUNS; do
    echo; "$BIN/python" bench/bench_box.py --redraw "$HERE/$r/box.json" --plot-dir "$HERE/$r"
done
