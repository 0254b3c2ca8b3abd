"""Where a box map's speed is lost: per commanded vx (and per commanded yaw rate), the mean achieved value over the
map's commands and its ratio to the command, from `bench/bench_box.py --json` files (their ``map``).

    python docs/results/2026-12-25-step/by_command.py NAME=BOX.json [...]
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np


def main() -> None:
    rows = []
    for arg in sys.argv[1:]:
        name, path = arg.split("=", 1)
        d = json.loads(Path(path).read_text())
        commands, achieved = np.array(d["map"]["commands"]), np.array(d["map"]["achieved"])
        cells = []
        for axis in (0, 2):
            for value in sorted(set(commands[:, axis])):
                if value:
                    at = commands[:, axis] == value
                    cells.append((axis, value, achieved[at, axis].mean()))
        rows.append((name, d.get("mapped_iteration"), cells))
    heads = [f"{'vx' if a == 0 else 'wz'}* {v:+.1f}" for a, v, _ in rows[0][2]]
    print("| map | checkpoint | " + " | ".join(heads) + " |")
    print("|---|---|" + "---|" * len(heads))
    for name, it, cells in rows:
        print(f"| {name} | {it} | " + " | ".join(f"{m:+.3f} ({m / v:.2f})" for _, v, m in cells) + " |")


if __name__ == "__main__":
    main()
