#!/usr/bin/env bash
# Prints this folder's tables from the committed files: the fall rates of the exported policies over 8 draws of the
# map (and the baselines of ../2026-12-24-select/), the training's figures at fixed sample counts, where each newest
# map's speed is lost per command, and redraws each run's figures (bench/bench_box.py --redraw).
source "$(dirname "$0")/../redraw_env.sh"
S="$HERE/../2026-12-24-select"
W="$HERE/../2026-12-24-weight"
"$BIN/python" "$ROOT/docs/results/2026-12-24-corners/fall_rates.py" \
    "ada_s1 (box_yaw) box choice 800=$S/ada_s1/selbox_fall_rate.json" \
    "selbox_s2 (box_yaw) exported 750=$S/selbox_s2/box_fall_rate.json" \
    "speed_s1 (box_speed) exported 450=$HERE/speed_s1/box_fall_rate.json" \
    "fall10_s1 (box_fall10) exported=$HERE/fall10_s1/box_fall_rate.json" \
    "fall10_s2 (box_fall10) exported=$HERE/fall10_s2/box_fall_rate.json" \
    "fall10_s3 (box_fall10, unseen seed) exported=$HERE/fall10_s3/box_fall_rate.json"
echo; "$BIN/python" "$W/by_samples.py" "$W/ada_s1" "$S/selbox_s2" "$HERE/speed_s1" "$HERE/fall10_s1" "$HERE/fall10_s2" "$HERE/fall10_s3"
echo; "$BIN/python" "$HERE/by_command.py" "ada_s1 newest=$W/ada_s1/box.json" "selbox_s2 newest=$S/selbox_s2/box.json" \
    "speed_s1 newest=$HERE/speed_s1/box.json" "fall10_s1 newest=$HERE/fall10_s1/box.json" \
    "fall10_s2 newest=$HERE/fall10_s2/box.json" "fall10_s3 newest=$HERE/fall10_s3/box.json"
for r in speed_s1 fall10_s1 fall10_s2 fall10_s3; do
    echo; "$BIN/python" bench/bench_box.py --redraw "$HERE/$r/box.json" --plot-dir "$HERE/$r"
done
