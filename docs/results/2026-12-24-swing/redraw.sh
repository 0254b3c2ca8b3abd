#!/usr/bin/env bash
# Prints this folder's tables from the committed JSON files (../2026-12-23-box/compare.py): the runs on the library
# with the servo-feasible cycles (their 6.2 M and 8.6 M checkpoints, the exported selected checkpoint, the newest)
# beside the --command-sampling focus runs of ../2026-12-24-focus/ they repeat on the old library; the same over the
# old library's reachable box (--box); the map's achieved vx per commanded vx; the sideways commands; which servos
# sit at their envelope (each run's box_envelope.json, bench/box_envelope.py); what each library's cycles ask of the
# servos (demand/, bench/cycle_demand.py --redraw); and redraws each run's three figures (bench/bench_box.py --redraw).
source "$(dirname "$0")/../redraw_env.sh"
FOC="$HERE/../2026-12-24-focus"
base=(); for s in "" _s2 _s3; do base+=("focus_yaw$s=$FOC/focus_yaw$s/box.json"); done
sel=("focus_yaw selected (exported)=$FOC/focus_yaw/box_selected.json"
     "focus_yaw_s3 selected (exported)=$FOC/focus_yaw_s3/box_selected.json")
"$BIN/python" "$BOX/compare.py" "${sel[@]}" "${base[@]}" "$HERE"
echo; echo "Over the old library's reachable box (vx -0.4:0.4, vy -0.15:0.15, wz -1:1):"
"$BIN/python" "$BOX/compare.py" --box "vx=-0.4:0.4,vy=-0.15:0.15,wz=-1:1" "${sel[@]}" "${base[@]}" "$HERE"
echo; "$BIN/python" "$BOX/compare.py" --rows "${base[@]}" "$HERE"
echo; "$BIN/python" "$BOX/compare.py" --lateral "${base[@]}" "$HERE"
env=(); for f in "$HERE"/*/box_envelope*.json; do
    [ -f "$f" ] || continue
    n=$(basename "$(dirname "$f")"); [ "$(basename "$f")" = box_envelope_exported.json ] && n="$n exported"
    env+=("$n=$f")
done
for f in "$FOC"/*/box_envelope.json; do env+=("$(basename "$(dirname "$f")")=$f"); done
echo; "$BIN/python" "$BOX/compare.py" --envelope "${env[@]}"
echo; (cd bench && "$BIN/python" cycle_demand.py --redraw "$HERE/demand/cycle_demand.json")
for j in "$HERE"/*/box.json; do
    echo; "$BIN/python" bench/bench_box.py --redraw "$j" --plot-dir "$(dirname "$j")"
done
