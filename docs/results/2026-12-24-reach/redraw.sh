#!/usr/bin/env bash
# Prints this folder's command-box tables from the committed JSON files (../2026-12-23-box/compare.py): these runs
# (their 6.2 M and 8.6 M checkpoints, the checkpoint the held-out schedule selects, the newest) beside the box_yaw
# runs of ../2026-12-24-lateral/ and ../2026-12-24-widebox/ that they repeat with --reach grid; the map's sideways
# commands; the map's achieved vx per commanded vx; the speed ceiling in `play`'s physics (ceiling/, from
# ../2026-12-24-widebox/ceiling.sh) and backward (backward/); the selection of ../2026-12-24-{lateral,widebox}/'s runs after the fact
# (selected/, bench/bench_box.py --select); and redraws each run's three figures (bench/bench_box.py --redraw).
source "$(dirname "$0")/../redraw_env.sh"
LAT="$HERE/../2026-12-24-lateral"
WIDE="$HERE/../2026-12-24-widebox"
"$BIN/python" "$BOX/compare.py" "wide_yaw=$LAT/wide_yaw/box.json" "wide_yaw_s2=$LAT/wide_yaw_s2/box.json" \
    "wide_yaw_s3=$LAT/wide_yaw_s3/box.json" "wideA_yaw=$WIDE/wideA_yaw/box.json" "wideA_yaw_s2=$WIDE/wideA_yaw_s2/box.json" \
    "$HERE"
if compgen -G "$HERE/selected/*.json" > /dev/null; then
    echo; echo "The same runs' checkpoint chosen by the held-out schedule after the fact (bench/bench_box.py --select):"
    sel=(); for f in "$HERE"/selected/*.json; do sel+=("$(basename "$f" .json) selected=$f"); done
    "$BIN/python" "$BOX/compare.py" "${sel[@]}"
fi
echo; "$BIN/python" "$BOX/compare.py" --lateral "wide_yaw=$LAT/wide_yaw/box.json" "wide_yaw_s2=$LAT/wide_yaw_s2/box.json" \
    "$HERE"
echo; "$BIN/python" "$BOX/compare.py" --rows "wide_yaw=$LAT/wide_yaw/box.json" "wide_yaw_s2=$LAT/wide_yaw_s2/box.json" \
    "wide_yaw_s3=$LAT/wide_yaw_s3/box.json" "wideA_yaw=$WIDE/wideA_yaw/box.json" "wideA_yaw_s2=$WIDE/wideA_yaw_s2/box.json" \
    "$HERE"
if compgen -G "$HERE/ceiling/*.json" > /dev/null; then
    echo; "$BIN/python" "$BOX/compare.py" --ceiling "$HERE"/ceiling/*.json
fi
if compgen -G "$HERE/backward/*.json" > /dev/null; then
    echo; "$BIN/python" "$BOX/compare.py" --ceiling "$HERE"/backward/*.json
fi
for j in "$HERE"/*/box.json; do
    echo; "$BIN/python" bench/bench_box.py --redraw "$j" --plot-dir "$(dirname "$j")"
done
