#!/usr/bin/env bash
# Prints this folder's tables from the committed files: the fall rates of the exported policies and of the newest
# checkpoints over 8 draws of the map, beside the baselines of ../2026-12-25-ramp/ and ../2026-12-25-step/, the
# training's figures at fixed sample counts, where each map's speed is lost per command, and redraws each run's
# figures (bench/bench_box.py --redraw).
source "$(dirname "$0")/../redraw_env.sh"
R="$HERE/../2026-12-25-ramp"
T="$HERE/../2026-12-25-step"
W="$HERE/../2026-12-24-weight"
RUNS=$(cd "$HERE" && ls -d edge*_s* | tr '\n' ' ')
ARGS=("fall10_s1 (-10) exported=$T/fall10_s1/box_fall_rate.json" "fall10_s2 (-10) exported=$T/fall10_s2/box_fall_rate.json"
      "ramp_s1 (ramp) exported=$R/ramp_s1/box_fall_rate.json" "ramp_s1 (ramp) newest=$R/ramp_s1/newest_fall_rate.json"
      "ramp_s2 (ramp) exported=$R/ramp_s2/box_fall_rate.json" "ramp_s2 (ramp) newest=$R/ramp_s2/newest_fall_rate.json")
for r in $RUNS; do
    ARGS+=("$r exported=$HERE/$r/box_fall_rate.json")
    [ -f "$HERE/$r/newest_fall_rate.json" ] && ARGS+=("$r newest=$HERE/$r/newest_fall_rate.json")
done
"$BIN/python" "$ROOT/docs/results/2026-12-24-corners/fall_rates.py" "${ARGS[@]}"
echo; "$BIN/python" "$W/by_samples.py" "$R/ramp_s1" "$R/ramp_s2" $(for r in $RUNS; do echo "$HERE/$r"; done)
BY=()
for r in $RUNS; do
    [ -f "$HERE/$r/box.json" ] && BY+=("$r newest=$HERE/$r/box.json")
done
echo; "$BIN/python" "$T/by_command.py" "ramp_s1 newest=$R/ramp_s1/box.json" "ramp_s2 newest=$R/ramp_s2/box.json" "${BY[@]}"
for r in $RUNS; do
    [ -f "$HERE/$r/box.json" ] || continue  # edgef_s1: no newest map (the session's time)
    echo; "$BIN/python" bench/bench_box.py --redraw "$HERE/$r/box.json" --plot-dir "$HERE/$r"
done
