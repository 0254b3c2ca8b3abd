#!/usr/bin/env bash
# Prints this folder's tables from the committed files: the first and stable walks, the first fall-free and last
# evaluations of each run (runs_table.py of 2026-12-18-robots), and each run's last policy in the training physics
# (bench_learning's 20 s evaluation, 16 robots) beside play's physics (gaitref play, 1 robot, 20 s; and
# gaitref eval --sim-to-sim, 16 robots, 20 s).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
PY="${BIN:-.venv/bin}/python"
"$PY" "$HERE/../2026-12-18-robots/runs_table.py" "$HERE"
echo
"$PY" - "$HERE" <<'PYEOF'
import json, pathlib, sys
def cells(w):
    vx, vy, wz = w["achieved"]
    return (f"vx {vx:+.3f} vy {vy:+.3f} wz {wz:+.3f}; hops {w['hop_rate_hz']:.2f}/s; sliding "
            f"{w['stance_slip_mps'] * 100:.1f} cm/s; {'walks' if w['walks'] else 'fails ' + '; '.join(w['failed_checks'])}")
print("| run | samples | training physics (16 robots, 20 s) | play's physics (1 robot, 20 s) | play's physics (16 robots, 20 s) |")
print("|---|---|---|---|---|")
for p in sorted(pathlib.Path(sys.argv[1]).glob("*_bench.json")):
    b = json.loads(p.read_text())
    play = p.with_name(p.name.replace("_bench.json", "_play.json"))
    s2s = p.with_name(p.name.replace("_bench.json", "_s2s.json"))
    w = json.loads(play.read_text())["walk"] if play.exists() else None
    w16 = json.loads(s2s.read_text()) if s2s.exists() else None
    print(f"| {p.name[:-11]} | {b['samples'] / 1e6:.2f} M | {cells(b['eval_20s'])} | {cells(w) if w else 'not run'} | "
          f"{cells(w16) if w16 else 'not run'} |")
PYEOF
