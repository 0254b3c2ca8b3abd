#!/usr/bin/env bash
# Prints this folder's tables from the committed files: --select box against --select schedule on six finished
# command-box runs (selections.py: the choices, their probe falls and their fall rates over 8 held-out draws of the
# map), every box candidate of each run, and the seed-5 and seed-2 runs trained with --select box (its fall rate; its map's
# figures are redrawn by bench/bench_box.py --redraw).
source "$(dirname "$0")/../redraw_env.sh"
W="$HERE/../2026-12-24-weight"
C="$HERE/../2026-12-24-corners"
runs=()
for s in 1 2 4; do runs+=("ada_s$s=$W/ada_s$s:$HERE/ada_s$s:$C/baseline/ada_s${s}_fall_rate.json"); done
runs+=("f4_s1=$C/f4_s1:$HERE/f4_s1:$C/baseline/f4_s1_fall_rate.json")
for s in 1 2; do runs+=("legs_s$s=$C/legs_s$s:$HERE/legs_s$s:$C/legs_s$s/box_fall_rate.json"); done
"$BIN/python" "$HERE/selections.py" "${runs[@]}"
echo; "$BIN/python" "$HERE/selections.py" --candidates "${runs[@]}"
echo; "$BIN/python" "$C/fall_rates.py" "selbox_s5 exported (938)=$HERE/selbox_s5/box_fall_rate.json" \
    "selbox_s5 the schedule's choice (800)=$HERE/selbox_s5/schedule_choice_800_fall_rate.json" \
    "selbox_s2 exported (750)=$HERE/selbox_s2/box_fall_rate.json"
echo; "$BIN/python" "$W/by_samples.py" "$HERE/selbox_s5" "$HERE/selbox_s2" "$W/ada_s1" "$W/ada_s2" "$W/ada_s4"
for r in selbox_s5 selbox_s2; do
    echo; "$BIN/python" bench/bench_box.py --redraw "$HERE/$r/box.json" --plot-dir "$HERE/$r"
done
