#!/usr/bin/env bash
# Prints this folder's tables from the committed files and redraws noise_curves.png: the first and stable walks,
# the first fall-free and last evaluations (runs_table.py of 2026-12-18-robots), the noise's curves (curves.py),
# and bench/noise_gap.py's comparisons (gap_*.json, from the runs, which are not kept).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
PY="${BIN:-.venv/bin}/python"
"$PY" "$HERE/../2026-12-18-robots/runs_table.py" "$HERE"
echo
"$PY" "$HERE/curves.py"
echo
"$PY" - "$HERE" <<'PYEOF'
import json, pathlib, sys
print("| policy (20 s, 16 robots, nominal physics) | action std | vx mean action / with noise | hops/s | sliding [cm/s] |")
print("|---|---|---|---|---|")
for p in sorted(pathlib.Path(sys.argv[1]).glob("gap_*.json")):
    d = json.loads(p.read_text())
    m, n = d["mean_action"], d["with_noise"]
    print(f"| {p.stem[4:]} | {d['action_std']:.3f} | {m['achieved'][0]:+.3f} / {n['achieved'][0]:+.3f} | "
          f"{m['hop_rate_hz']:.2f} / {n['hop_rate_hz']:.2f} | {m['stance_slip_mps'] * 100:.1f} / "
          f"{n['stance_slip_mps'] * 100:.1f} |")
PYEOF
