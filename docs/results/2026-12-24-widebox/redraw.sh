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
"$BIN/python" - "$LAT"/wide*/box.json "$HERE"/wide*/box.json <<'PY'
import json, sys
import numpy as np
from rl.evaluation.box import MapReport, within_bounds_mask
print("| run | achieved vx at vx* = -0.3 / -0.1 / +0.1 / +0.3 / +0.5 (mean over the map's 15 commands each) "
      "| map commands missed at vx* = +0.5 | missed elsewhere |")
print("|---|---|---|---|")
for f in sys.argv[1:]:
    m = json.load(open(f))["map"]
    c, a = np.array(m["commands"]), np.array(m["achieved"])
    ok = within_bounds_mask(MapReport(**m))
    vx = sorted(set(np.round(c[:, 0], 3)))
    top = np.isclose(c[:, 0], 0.5)
    row = " / ".join(f"{np.nanmean(a[np.isclose(c[:, 0], v), 0]):+.3f}" for v in vx)
    print(f"| {f.split('/')[-3]}/{f.split('/')[-2]} | {row} | {int((~ok & top).sum())} of 15 | {int((~ok & ~top).sum())} of 60 |")
PY
echo
"$BIN/python" - "$HERE"/ceiling/*.json <<'PY'
import json, re, sys
print("| run | vx* | achieved vx | steps/s (reference 3.33) | step length [m] | double support | at the envelope | walks |")
print("|---|---|---|---|---|---|---|---|")
for f in sys.argv[1:]:
    n, vx = re.fullmatch(r"(.+)_vx([0-9.]+)\.json", f.rsplit("/", 1)[-1]).groups()
    w = json.load(open(f))["walk"]
    v, hz = w["achieved"][0], w["step_frequency_hz"]
    print(f"| {n} | {vx} | {v:+.3f} | {hz:.2f} | {v / hz if hz else float('nan'):.3f} | "
          f"{w['double_support_fraction']:.2f} | {w['envelope_fraction']:.2f} | "
          f"{'yes' if w['walks'] else 'no: ' + '; '.join(w['failed_checks'])} |")
PY
for j in "$HERE"/wide*/box.json; do
    echo; "$BIN/python" bench/bench_box.py --redraw "$j" --plot-dir "$(dirname "$j")"
done
