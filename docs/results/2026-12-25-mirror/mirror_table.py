"""The table of `bench/mirror_gap.py --json` files: per policy, its departure from the left/right mirror (the mean
squared gap between its action on a mirrored observation and the mirror of its action, over all joints and over the
imitated ones) beside the map's yaw gain, over the left and the right turns alone.

    python docs/results/2026-12-25-mirror/mirror_table.py NAME=MIRROR_GAP.json [...]
"""

from __future__ import annotations

import json
import sys
from pathlib import Path


def main() -> None:
    print("| policy | mirror gap, all joints | imitated joints | yaw gain | left turns | right turns | "
          "left - right |")
    print("|---|---|---|---|---|---|---|")
    for arg in sys.argv[1:]:
        name, path = arg.split("=", 1)
        d = json.loads(Path(path).read_text())
        left, right = d["wz_gain_left"], d["wz_gain_right"]
        print(f"| {name} ({d['checkpoint']}) | {d['gap_all']:.4f} | {d['gap_imitated']:.4f} | {d['wz_gain']:.3f} | "
              f"{left:.3f} | {right:.3f} | {left - right:+.3f} |")


if __name__ == "__main__":
    main()
