"""Per run of this folder (or the run folders given), the training's own figures at fixed sample counts: the periodic
evaluation's vx at the target (0.3, 0, 0; 16 robots), Performance and Imitation (r^P and r^I over R*), the mean
performance weight w^P and the focus's command mastery, from each run's box_progress.csv (the row nearest each count).

    python docs/results/2026-12-24-weight/by_samples.py [RUN_FOLDER ...]
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

MILESTONES_M = (2.5, 5, 10, 15, 20, 30)


def rows_at(path: Path) -> list[tuple[float, dict[str, str] | None]]:
    rows = [r for r in csv.DictReader(path.open()) if r.get("eval_vx")]
    out = []
    for m in MILESTONES_M:
        want = m * 1e6
        near = min(rows, key=lambda r: abs(float(r["samples"]) - want)) if rows else None
        out.append((m, near if near and abs(float(near["samples"]) - want) < 0.6e6 else None))
    return out


def main() -> None:
    here = Path(__file__).resolve().parent
    runs = [Path(a) for a in sys.argv[1:]] or sorted(p for p in here.iterdir() if (p / "box_progress.csv").is_file())
    print("| run | samples | eval vx at (0.3, 0, 0) | Performance | Imitation | mean w^P | command mastery |")
    print("|---|---|---|---|---|---|---|")
    for run in runs:
        for m, r in rows_at(run / "box_progress.csv"):
            if r is None:
                continue
            print(f"| {run.name} | {m:g} M | {float(r['eval_vx']):+.3f} | {float(r['performance']):.3f} | "
                  f"{float(r['imitation']):.3f} | {float(r['omega_mean']):.2f} | {float(r['command_mastery']):.2f} |")


if __name__ == "__main__":
    main()
