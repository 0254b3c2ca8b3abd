"""Tables of `--select box` against `--select schedule` on finished command-box runs, from the committed files.

    python docs/results/2026-12-24-select/selections.py NAME=RUN_DOCS:SELECT_DIR:SCHEDULE_FALL_RATE [...]

RUN_DOCS: the run's folder of committed files (its ``selection.json``, the `--select schedule` choice, and
``box_progress.csv``); SELECT_DIR: this folder's files for the run (``box_selected_box.json``, `bench/bench_box.py
--select box`, and ``selbox_fall_rate.json``, `bench/box_fall_rate.py` on its choice); SCHEDULE_FALL_RATE: the
`bench/box_fall_rate.py` file of the schedule's choice (8 draws). With ``--candidates`` it prints every candidate
of the box selection instead.
"""

from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

import numpy as np


def samples_at(progress: Path, iteration: int) -> int:
    with progress.open() as f:
        for row in csv.DictReader(f):
            if int(row["iteration"]) == iteration:
                return int(float(row["samples"]))
    raise SystemExit(f"{progress}: no row for iteration {iteration}")


def rate(d: dict) -> str:
    draws = d["draws"]
    within = [r["within_bounds"] for r in draws]
    return (f"{d['falls_in_reachable_box']} ({d['falls_in_reachable_box'] / d['robots_started']:.2%}) | "
            f"{d['draws_without_fall']} of {len(draws)} | {np.mean(within):.1f} | "
            f"{np.mean([r['vx_gain'] for r in draws]):.3f} / {np.mean([r['wz_gain'] for r in draws]):.3f}")


def main() -> None:
    args = sys.argv[1:]
    candidates = "--candidates" in args
    args = [a for a in args if a != "--candidates"]
    if candidates:
        print("| run | checkpoint | schedule score | schedule falls | starts fallen (of 800) | starts tracking error "
              "| chosen |")
        print("|---|---|---|---|---|---|---|")
    else:
        print("| run | selection | checkpoint | samples | starts fallen on the probe (of 800) | robots fallen on the "
              "8 maps (of 2400) | maps without a fall | within both bounds (mean of 8) | vx / yaw gain (means) |")
        print("|---|---|---|---|---|---|---|---|---|")
    for arg in args:
        name, paths = arg.split("=", 1)
        docs, sel_dir, sched_rate = (Path(p) for p in paths.split(":"))
        box = json.loads((sel_dir / "box_selected_box.json").read_text())
        sel = box["selection"]
        by_it = {c["iteration"]: c for c in sel["candidates"]}
        if candidates:
            for c in sel["candidates"]:
                score = "inf" if c["score"] is None else f"{c['score']:.2f}"
                chosen = "**yes**" if c["iteration"] == sel["iteration"] else ""
                print(f"| {name} | {c['iteration']} | {score} | {c['falls']} | {c['starts']['falls']} | "
                      f"{c['starts']['tracking_error']:.2f} | {chosen} |")
            continue
        chosen_s = json.loads((docs / "selection.json").read_text())["iteration"]
        chosen_b = sel["iteration"]
        for label, it, fr in (("schedule", chosen_s, json.loads(sched_rate.read_text())),
                              ("**box**", chosen_b, json.loads((sel_dir / "selbox_fall_rate.json").read_text()))):
            probe = by_it[it]["starts"]["falls"] if it in by_it else "-"
            print(f"| {name} | {label} | {it} | {samples_at(docs / 'box_progress.csv', it) / 1e6:.1f} M | {probe} | "
                  f"{rate(fr)} |")


if __name__ == "__main__":
    main()
