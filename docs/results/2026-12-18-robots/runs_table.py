"""The training table of docs/robots.md (2026-12-18) from the runs' files kept here.

    python docs/results/2026-12-18-robots/runs_table.py [FOLDER]

FOLDER (default: this one) holds the runs' files, e.g. docs/results/2026-12-18-stance-anchor.

Each <name>_progress.csv / <name>_walking.json pair is one run (copied from its run folder); a row gives
the first walk and the first stable walk by criterion v2 (wall time and samples, or "no"), the first
evaluation that walks or else the first in which no robot fell (with its first failed check), and the last
evaluation (all its failed checks).
"""

from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

HERE = Path(__file__).parent


def _walk(entry: dict | None) -> str:
    return "no" if not entry else f"{entry['wall_s']:.0f} s, {entry['samples'] / 1e6:.2f} M"


def main() -> None:
    here = Path(sys.argv[1]) if len(sys.argv) > 1 else HERE
    print("| run | walks (first) | walks stably | first walking or fall-free evaluation | last evaluation |")
    print("|---|---|---|---|---|")
    for walking in sorted(here.glob("*_walking.json")):
        name = walking.name[: -len("_walking.json")]
        w = json.loads(walking.read_text())
        rows = [r for r in csv.DictReader(open(here / f"{name}_progress.csv")) if r.get("eval_failed") is not None
                and r.get("eval_vx") not in (None, "")]
        # the first evaluation that walks, else the first in which no robot fell
        best = min(rows, key=lambda r: (r["eval_failed"] != "", "fell" in r["eval_failed"]))
        last = w["last_evaluation"]
        closest = f"{float(best['wall_s']):.0f} s: vx {float(best['eval_vx']):+.2f}, {best['eval_failed'] or 'walks'}"
        final = (f"{last['wall_s']:.0f} s, {last['samples'] / 1e6:.2f} M: vx {last['achieved'][0]:+.3f}; "
                 + ("walks" if last["walks"] else "; ".join(last["failed_checks"])))
        print(f"| {name} | {_walk(w['time_to_walk'])} | {_walk(w['stable_walk'])} | {closest} | {final} |")


if __name__ == "__main__":
    main()
