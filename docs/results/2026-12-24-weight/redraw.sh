#!/usr/bin/env bash
# Prints this folder's tables from the committed files (../2026-12-23-box/compare.py): the command-box runs on the
# servo-feasible library of ../2026-12-24-swing/, re-run on a faster machine (Ada, seeds 1, 2 and the unseen 4) and
# with a fixed weight (dm0.8, seed 1), beside that folder's runs; the map's vx per commanded vx; the envelope, rhythm
# and stride of each exported policy (bench/box_envelope.py --exported); the training's own figures by samples
# (by_samples.py); and redraws each run's three figures (bench/bench_box.py --redraw).
source "$(dirname "$0")/../redraw_env.sh"
SW="$HERE/../2026-12-24-swing"
old=(); for s in 1 2 3; do old+=("low_s$s (2026-12-24 afternoon) selected=$SW/low_s$s/box_selected.json"); done
"$BIN/python" "$BOX/compare.py" "${old[@]}" "$HERE"
echo; "$BIN/python" "$BOX/compare.py" --rows "$HERE"
env=(); for f in "$HERE"/*/box_envelope_exported.json; do env+=("$(basename "$(dirname "$f")") exported=$f"); done
echo; "$BIN/python" "$BOX/compare.py" --envelope "${env[@]}"
echo; "$BIN/python" "$HERE/by_samples.py" "$HERE"/*/ "$SW/low_s1" "$SW/low_s2" "$SW/low_s3"
for j in "$HERE"/*/box.json; do
    echo; "$BIN/python" bench/bench_box.py --redraw "$j" --plot-dir "$(dirname "$j")"
done
