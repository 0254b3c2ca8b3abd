"""The table of `bench/box_fall_rate.py --json` files: per policy, the robots fallen inside the reachable box over
all draws of the start states, the draws without a fall there, and the spread of the count within both bounds.

    python docs/results/2026-12-24-corners/fall_rates.py NAME=FALL_RATE.json [...]
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np


def main() -> None:
    print("| policy | draws | robots fallen inside the reachable box (of those started) | draws without a fall there "
          "| within both bounds, min-max (mean) | vx / yaw gain (means) |")
    print("|---|---|---|---|---|---|")
    for arg in sys.argv[1:]:
        name, path = arg.split("=", 1)
        d = json.loads(Path(path).read_text())
        draws = d["draws"]
        within = [r["within_bounds"] for r in draws]
        print(f"| {name} | {len(draws)} | {d['falls_in_reachable_box']} of {d['robots_started']} "
              f"({d['falls_in_reachable_box'] / d['robots_started']:.2%}) | {d['draws_without_fall']} of {len(draws)} "
              f"| {min(within)}-{max(within)} ({np.mean(within):.1f}) | "
              f"{np.mean([r['vx_gain'] for r in draws]):.3f} / {np.mean([r['wz_gain'] for r in draws]):.3f} |")


if __name__ == "__main__":
    main()
