"""Whether each run of a results folder walks, and whether it holds it, from its committed files.

    python docs/results/2026-12-21-targets/walks.py [FOLDER]

One row per ``<name>_progress.csv`` with its ``<name>_walking.json`` (criterion v2; "stably" = the
``stable_evaluations`` periodic evaluations in a row that ``walking.json`` names): the first confirmed walk and
the first stable walk (wall time, samples), how many periodic evaluations walked from the first walk on, the
run's mean throughput, and its last periodic evaluation (wall time, samples, vx, vy, wz and the failed checks).
"""

from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

from gaitref.criterion import check_name

HERE = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parent


def _at(record: dict | None) -> str:
    return "-" if not record else f"{record['wall_s']:.0f} s, {record['samples'] / 1e6:.2f} M"


def main() -> None:
    print("| run | first walk | walks stably | walking evaluations from the first walk on | samples/s | "
          "last evaluation: wall, samples | vx, vy, wz | fails |")
    print("|---|---|---|---|---|---|---|---|")
    for walking in sorted(HERE.glob("*_walking.json")):
        name = walking.name[: -len("_walking.json")]
        with open(HERE / f"{name}_progress.csv") as f:
            rows = list(csv.DictReader(f))
        record = json.loads(walking.read_text())
        first, stable, last = record["time_to_walk"], record["stable_walk"], record["last_evaluation"]
        evals = [r for r in rows if r["walks"] != ""]
        since = [r for r in evals if first and int(r["iteration"]) >= first["iteration"]]
        held = f"{sum(r['walks'] == '1' for r in since)} of {len(since)}" if first else "-"
        rate = float(rows[-1]["samples"]) / float(rows[-1]["wall_s"])
        fails = "walks" if last["walks"] else ", ".join(check_name(c) for c in last["failed_checks"])
        print(f"| {name} | {_at(first)} | {_at(stable)} | {held} | {rate:.0f} | {_at(last)} | "
              f"{last['achieved'][0]:+.3f}, {last['achieved'][1]:+.3f}, {last['achieved'][2]:+.3f} | {fails} |")


if __name__ == "__main__":
    main()
