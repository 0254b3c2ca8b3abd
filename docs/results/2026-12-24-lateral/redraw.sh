#!/usr/bin/env bash
# Prints this folder's command-box tables from the committed JSON files (../2026-12-23-box/compare.py: these runs
# and their earlier checkpoints beside the 2026-12-21 baseline and ../2026-12-23-yaw/'s box_yaw; the map's sideways
# commands; the turn split of bench/box_turn.py), the falls of bench/box_falls.py, the libraries' leg overlap of
# bench/legs_overlap.py (totals), and redraws each run's three figures (bench/bench_box.py --redraw).
source "$(dirname "$0")/../redraw_env.sh"
YAW="$HERE/../2026-12-23-yaw"
BASE="docs/results/2026-12-21-late/box/box.json"
"$BIN/python" "$BOX/compare.py" "baseline (2026-12-21)=$BASE" "box_yaw (seed 1)=$YAW/box_yaw/box.json" \
    "box_yaw seed 2=$YAW/box_yaw_s2/box.json" "box_yaw seed 3=$YAW/box_yaw_s3/box.json" "$HERE"
echo; "$BIN/python" "$BOX/compare.py" --lateral "baseline (2026-12-21)=$BASE" "box_yaw=$YAW/box_yaw/box.json" \
    "box_yaw seed 2=$YAW/box_yaw_s2/box.json" "box_yaw seed 3=$YAW/box_yaw_s3/box.json" "$HERE"
echo; "$BIN/python" "$BOX/compare.py" --turn "box_yaw=$YAW/box_yaw/box_turn.json" "$HERE"
echo
for f in "$HERE"/falls/*.json "$HERE"/wide*/box_falls.json; do
    "$BIN/python" - "$f" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
f = d["fallen"]
early = sum(x["fall_time_s"] <= 2.0 for x in f)
touched = sum("x" in x["legs_touching_last_second"] for x in f)
print(f"{d['run']}: {len(f)} robots fell on the map: {early} within 2 s of the start, {touched} with the legs touching "
      "in their last second")
PY
done
echo
for f in "$HERE"/overlap_*.json; do
    "$BIN/python" - "$f" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
name = sys.argv[1].rsplit('/', 1)[-1]
if "overlap_m" in d:  # one reference
    o = d["overlap_m"]
    print(f"{name}: the legs overlap in {sum(x > 0 for x in o)} of {len(o)} frames (deepest {max(o) * 1000:.1f} mm)")
    sys.exit()
bad = [p for p in d["points"] if p["frames_overlapping"]]
deep = max((p["max_overlap_m"] for p in bad), default=0.0)
print(f"{name}: {len(bad)} of {len(d['points'])} reachable points with the legs overlapping "
      f"(deepest {deep * 1000:.1f} mm)")
PY
done
for j in "$HERE"/wide*/box.json; do
    echo; "$BIN/python" bench/bench_box.py --redraw "$j" --plot-dir "$(dirname "$j")"
done
