#!/usr/bin/env bash
# Prints this folder's tables from the committed files and redraws g1_curves.png: the first and stable walks, the
# first fall-free and last evaluations (runs_table.py of 2026-12-18-robots), when the training episodes reached
# 15 s and the last fall-free evaluation's speed (curves.py), and the sliding diagnostics (slip_*.json, written by
# bench/stance_slip.py from the runs, which are not kept).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
PY="${BIN:-.venv/bin}/python"
"$PY" "$HERE/../2026-12-18-robots/runs_table.py" "$HERE"
echo
"$PY" "$HERE/curves.py"
echo
"$PY" - "$HERE" <<'PYEOF'
import json, pathlib, sys
print("| diagnostic | criterion's sliding [cm/s] | slowest touching geom | per stance: net / path | foot yaw rate [rad/s] |")
print("|---|---|---|---|---|")
for p in sorted(pathlib.Path(sys.argv[1]).glob("slip_*.json")):
    d = json.loads(p.read_text())
    net, path = d.get("spell_net_speed_mps"), d.get("spell_path_speed_mps")
    spells = f"{net * 100:.1f} / {path * 100:.1f}" if net is not None else "-"
    print(f"| {p.stem} | {d['criterion_sliding_mps'] * 100:.1f} | {d['contact_slip_mps'] * 100:.1f} | {spells} | "
          f"{d['foot_yaw_rate_radps']:.2f} |")
PYEOF
