"""A results folder's tables from its committed files (this folder's, or FOLDER's: the same files).

    python docs/results/2026-12-21-clock/table.py [FOLDER]

Table 1, one row per run (``<name>_progress.csv`` and ``<name>_walking.json``): the evaluated vx at the last
evaluation at or before 2.5, 3.0 and 3.4 M samples (runs are compared at equal samples: their throughput
differed), the run's last periodic evaluation (wall time, samples, vx, wz, the failed checks) and the learned
clock's mean rate over the last 10 iterations. Table 2, one row per ``<name>_gait.json``
(``bench/clock_gait.py`` on the run's last policy, training physics, 16 robots, 20 s): speed, step frequency
and step length beside the reference's, time at the servos' torque-speed envelope, the clock's mean rate and
its rate over the cycle's eighths.
"""

from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

from gaitref.criterion import check_name

HERE = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parent
AT_SAMPLES = (2.5e6, 3.0e6, 3.4e6)


def _vx_at(rows: list[dict], samples: float) -> str:
    ev = [r for r in rows if r["eval_vx"] and float(r["samples"]) <= samples]
    return f"{float(ev[-1]['eval_vx']):+.2f}" if ev else "-"


def main() -> None:
    print("| run | evaluated vx at 2.5 / 3.0 / 3.4 M samples | last evaluation: wall, samples | vx, wz | fails | "
          "clock rate (last 10 it.) |")
    print("|---|---|---|---|---|---|")
    for walking in sorted(HERE.glob("*_walking.json")):
        name = walking.name[: -len("_walking.json")]
        with open(HERE / f"{name}_progress.csv") as f:
            rows = list(csv.DictReader(f))
        last = json.loads(walking.read_text())["last_evaluation"]
        if rows[0].get("clock_rate"):
            rate = f"{sum(float(r['clock_rate']) for r in rows[-10:]) / len(rows[-10:]):.3f}"
        elif "_clock" in name:
            rate = "not logged"  # run before the column existed
        else:
            rate = "reference clock"
        fails = "walks" if last["walks"] else ", ".join(check_name(c) for c in last["failed_checks"])
        print(f"| {name} | {' / '.join(_vx_at(rows, s) for s in AT_SAMPLES)} | {last['wall_s']:.0f} s, "
              f"{last['samples'] / 1e6:.2f} M | {last['achieved'][0]:+.3f}, {last['achieved'][2]:+.3f} | {fails} | "
              f"{rate} |")
    print()
    print("| run | vx (reference) | steps/s (reference) | step length m (reference) | at the envelope | clock rate: "
          "mean; by eighth of the cycle |")
    print("|---|---|---|---|---|---|")
    for p in sorted(HERE.glob("*_gait.json")):
        g = json.loads(p.read_text())
        by = " ".join(f"{r:.2f}" for r in g["clock_rate_by_cycle_eighth"])
        print(f"| {p.name[:-10]} | {g['vx_mps']:+.3f} ({g['reference_vx_mps']:+.2f}) | {g['step_frequency_hz']:.2f} "
              f"({g['reference_step_frequency_hz']:.2f}) | {g['step_length_m']:.3f} "
              f"({g['reference_step_length_m']:.3f})"
              f" | {g['envelope_fraction']:.2f} | {g['clock_rate_mean']:.3f}; {by} |")


if __name__ == "__main__":
    main()
