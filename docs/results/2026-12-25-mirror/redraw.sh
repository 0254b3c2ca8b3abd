#!/usr/bin/env bash
# Prints this folder's tables from the committed files: the exported policies' fall rates over 8 draws of the map
# beside the runs without the mirror loss (../2026-12-25-edges/, ../2026-12-25-average/), each policy's gap to its
# left/right mirror with its yaw gain per side (bench/mirror_gap.py), and the training's figures at fixed sample counts.
source "$(dirname "$0")/../redraw_env.sh"
A="$ROOT/docs/results/2026-12-25-average"
E="$ROOT/docs/results/2026-12-25-edges"
RUNS=$(cd "$HERE" && ls -d mir_s* | tr '\n' ' ')
ARGS=("edgef_s1 (before) exported=$E/edgef_s1/box_fall_rate.json" "edgef_s2 (before) exported=$E/edgef_s2/box_fall_rate.json"
      "edgef_s4 (before) exported=$A/edgef_s4/box_fall_rate.json" "avgg_s5 (before) exported=$A/avgg_s5/box_fall_rate.json")
for r in $RUNS; do ARGS+=("$r exported=$HERE/$r/box_fall_rate.json"); done
"$BIN/python" "$ROOT/docs/results/2026-12-24-corners/fall_rates.py" "${ARGS[@]}"
GAPS=()
for f in "$HERE"/gaps/*.json; do b=$(basename "$f" .json); GAPS+=("${b%%_[ma][ov]*}=$f"); done
for r in $RUNS; do GAPS+=("$r=$HERE/$r/mirror_gap.json"); done
echo; "$BIN/python" "$HERE/mirror_table.py" "${GAPS[@]}"
echo; "$BIN/python" "$ROOT/docs/results/2026-12-24-weight/by_samples.py" $(for r in $RUNS; do echo "$HERE/$r"; done) \
    "$E/edgef_s1" "$E/edgef_s2" "$A/edgef_s4" "$A/avgg_s5"
