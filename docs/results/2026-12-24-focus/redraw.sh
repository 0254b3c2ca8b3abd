#!/usr/bin/env bash
# Prints this folder's command-box tables from the committed JSON files (../2026-12-23-box/compare.py): these runs
# (--command-sampling focus --select schedule; their 6.2 M and 8.6 M checkpoints, the exported selected checkpoint,
# the newest) beside the box_yaw runs of ../2026-12-24-lateral/ they repeat with uniform sampling (and those runs'
# selected checkpoints, ../2026-12-24-reach/selected/); the map's achieved vx per commanded vx; which servos sit at
# their envelope (envelope/ and each run's box_envelope.json, bench/box_envelope.py); and redraws each run's three
# figures (bench/bench_box.py --redraw).
source "$(dirname "$0")/../redraw_env.sh"
LAT="$HERE/../2026-12-24-lateral"
SEL="$HERE/../2026-12-24-reach/selected"
base=(); for s in "" _s2 _s3; do
    base+=("wide_yaw$s=$LAT/wide_yaw$s/box.json" "wide_yaw$s selected=$SEL/wide_yaw$s.json")
done
"$BIN/python" "$BOX/compare.py" "${base[@]}" "$HERE"
echo; "$BIN/python" "$BOX/compare.py" --rows "wide_yaw=$LAT/wide_yaw/box.json" "wide_yaw_s2=$LAT/wide_yaw_s2/box.json" \
    "wide_yaw_s3=$LAT/wide_yaw_s3/box.json" "$HERE"
env=(); for f in "$HERE"/envelope/*.json "$HERE"/*/box_envelope.json; do
    [ -f "$f" ] || continue
    n=$(basename "$f" .json); [ "$n" = box_envelope ] && n=$(basename "$(dirname "$f")")
    env+=("$n=$f")
done
echo; "$BIN/python" "$BOX/compare.py" --envelope "${env[@]}"
for j in "$HERE"/*/box.json; do
    echo; "$BIN/python" bench/bench_box.py --redraw "$j" --plot-dir "$(dirname "$j")"
done
