#!/usr/bin/env bash
# Prints this folder's tables from the committed files: every later checkpoint of each run on the --select probe and
# on the held-out map (bench/selection_heldout.py's JSON), and the fall rates of edge5f_s2's exported policy and newest
# checkpoint beside the E = 0.25 runs of ../2026-12-25-edges/; redraws edge5f_s2's figures (bench/bench_box.py --redraw).
source "$(dirname "$0")/../redraw_env.sh"
E="$HERE/../2026-12-25-edges"
"$BIN/python" "$HERE/heldout_table.py" $(for r in edgef_s1 edgef_s2 edgef_s3; do echo "$r=$HERE/$r/selection_heldout.json"; done)
echo; "$BIN/python" "$HERE/heldout_table.py" "edge5f_s2=$HERE/edge5f_s2/selection_heldout.json"
ARGS=()
for r in edgef_s1 edgef_s2 edgef_s3; do
    ARGS+=("$r (E 0.25) exported=$E/$r/box_fall_rate.json")
    [ -f "$E/$r/newest_fall_rate.json" ] && ARGS+=("$r (E 0.25) newest=$E/$r/newest_fall_rate.json")
done
if [ -f "$HERE/edge5f_s2/box_fall_rate.json" ]; then
    ARGS+=("edge5f_s2 (E 0.5) exported=$HERE/edge5f_s2/box_fall_rate.json")
    [ -f "$HERE/edge5f_s2/newest_fall_rate.json" ] && ARGS+=("edge5f_s2 (E 0.5) newest=$HERE/edge5f_s2/newest_fall_rate.json")
    echo; "$BIN/python" "$ROOT/docs/results/2026-12-24-corners/fall_rates.py" "${ARGS[@]}"
    echo; "$BIN/python" "$ROOT/docs/results/2026-12-24-weight/by_samples.py" "$E/edgef_s2" "$HERE/edge5f_s2"
    echo; "$BIN/python" bench/bench_box.py --redraw "$HERE/edge5f_s2/box.json" --plot-dir "$HERE/edge5f_s2"
fi
