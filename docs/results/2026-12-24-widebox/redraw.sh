#!/usr/bin/env bash
# Prints this folder's command-box tables from the committed JSON files (../2026-12-23-box/compare.py: these runs
# and their earlier checkpoints beside ../2026-12-24-lateral/'s box_yaw runs on the issue's box; the map's sideways
# commands; the turn split of bench/box_turn.py), the map's achieved vx per commanded vx, the speed ceiling in
# `play`'s physics (ceiling/, from ceiling.sh), and redraws each run's three figures (bench/bench_box.py --redraw).
source "$(dirname "$0")/../redraw_env.sh"
LAT="$HERE/../2026-12-24-lateral"
"$BIN/python" "$BOX/compare.py" "wide (default rewards)=$LAT/wide/box.json" "wide_s2=$LAT/wide_s2/box.json" \
    "wide_yaw=$LAT/wide_yaw/box.json" "wide_yaw_s2=$LAT/wide_yaw_s2/box.json" "$HERE"
echo; "$BIN/python" "$BOX/compare.py" --lateral "wide_yaw=$LAT/wide_yaw/box.json" "wide_yaw_s2=$LAT/wide_yaw_s2/box.json" \
    "$HERE"
echo; "$BIN/python" "$BOX/compare.py" --turn "$HERE"
echo
rows=()
for f in "$LAT"/wide*/box.json "$HERE"/wide*/box.json; do
    d=$(dirname "$f"); rows+=("$(basename "$(dirname "$d")")/$(basename "$d")=$f")
done
"$BIN/python" "$BOX/compare.py" --rows "${rows[@]}"
echo
"$BIN/python" "$BOX/compare.py" --ceiling "$HERE"/ceiling/*.json
for j in "$HERE"/wide*/box.json; do
    echo; "$BIN/python" bench/bench_box.py --redraw "$j" --plot-dir "$(dirname "$j")"
done
