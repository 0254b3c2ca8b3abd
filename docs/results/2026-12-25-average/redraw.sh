#!/usr/bin/env bash
# Prints this folder's tables from the committed files: what --select box and gains pick with --select-average 5 on
# the held-out map (bench/selection_heldout.py --average 5 --only-picks), every average on the probe beside its members
# and, where mapped, on the held-out map beside its members (../2026-12-25-gains/'s every-checkpoint maps), and the
# fall rates of the exported policies of edgef_s4 and avgg_s5.
source "$(dirname "$0")/../redraw_env.sh"
G="$HERE/../2026-12-25-gains"
RUNS=(edgef_s1 edgef_s2 edgef_s3 edgef_s4)
"$BIN/python" "$G/heldout_table.py" $(for r in "${RUNS[@]}"; do echo "$r=$HERE/$r/selection_heldout_avg5.json"; done)
echo; "$BIN/python" "$HERE/averages.py" $(for r in "${RUNS[@]}"; do echo "$r=$HERE/$r/selection_heldout_avg5.json"; done)
HELD=()
for r in edgef_s1 edgef_s2 edgef_s3; do
    [ -d "$HERE/$r/averages" ] && HELD+=("$r=$G/$r/selection_heldout.json:$HERE/$r/averages")
done
if [ ${#HELD[@]} -gt 0 ]; then echo; "$BIN/python" "$HERE/averages.py" --held-out "${HELD[@]}"; fi
ARGS=()
for r in edgef_s4 avgg_s5; do
    [ -f "$HERE/$r/box_fall_rate.json" ] && ARGS+=("$r exported=$HERE/$r/box_fall_rate.json")
done
echo; "$BIN/python" "$ROOT/docs/results/2026-12-24-corners/fall_rates.py" "${ARGS[@]}"
