#!/usr/bin/env bash
# Prints this folder's tables from the committed files (../2026-12-23-box/compare.py): the command-box runs with the
# legs_touch penalty (examples/box_yaw_legs.toml, seeds 1 and 2) and with a stronger focus (--command-focus 4, seed
# 1) beside their baselines of ../2026-12-24-weight/ (the same setting without them); the map's vx per commanded vx;
# the envelope of each exported policy; the fall rates over 8 draws of the start states (bench/box_fall_rate.py);
# the training's own figures by samples; and redraws each run's three figures (bench/bench_box.py --redraw).
source "$(dirname "$0")/../redraw_env.sh"
W="$HERE/../2026-12-24-weight"
base=(); for s in 1 2 4; do base+=("ada_s$s (baseline) selected=$W/ada_s$s/box_selected.json"); done
"$BIN/python" "$BOX/compare.py" "${base[@]}" "$HERE"
echo; "$BIN/python" "$BOX/compare.py" --rows "$HERE" "$W"
env=(); for f in "$HERE"/*/box_envelope_exported.json; do env+=("$(basename "$(dirname "$f")") exported=$f"); done
echo; "$BIN/python" "$BOX/compare.py" --envelope "${env[@]}"
rates=(); for f in "$HERE"/*/box_fall_rate.json "$HERE"/baseline/*_fall_rate.json; do
    n=$(basename "$f" .json); [ "$n" = box_fall_rate ] && n=$(basename "$(dirname "$f")")
    rates+=("${n%_fall_rate}=$f"); done
echo; "$BIN/python" "$HERE/fall_rates.py" "${rates[@]}"
echo; "$BIN/python" "$W/by_samples.py" "$HERE"/legs_s1 "$HERE"/legs_s2 "$HERE"/f4_s1 "$W/ada_s1" "$W/ada_s2"
for j in "$HERE"/*/box.json; do
    echo; "$BIN/python" bench/bench_box.py --redraw "$j" --plot-dir "$(dirname "$j")"
done
