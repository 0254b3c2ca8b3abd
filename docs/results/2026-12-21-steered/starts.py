"""The basin maps and start-rate evaluations of this folder's (or FOLDER's) ``*_start*.json``
(``bench/steered_start.py``).

    python docs/results/2026-12-21-steered/starts.py [FOLDER]

One row per file: the physics, the start rates whose robots settle at a negative rate (the reference played
backwards in time) and at a positive one, the mean settled rate and vx of each group, the critic's choice of
start and the 20 s walking evaluation from it and from the reference's rate, 1.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from gaitref.criterion import check_name

HERE = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parent


def _group(basins: list[dict], negative: bool) -> str:
    g = [b for b in basins if (b["settled_rate"] < 0) == negative and b["stayed_up"]]
    if not g:
        return "-"
    starts = f"{min(b['start_rate'] for b in g):+.2f}..{max(b['start_rate'] for b in g):+.2f}"
    rate = sum(b["settled_rate"] for b in g) / len(g)
    vx = sum(b["vx_mps"] for b in g) / len(g)
    return f"{len(g)} starts ({starts}): rate {rate:+.2f}, vx {vx:+.3f}"


def _evaluation(rep: dict) -> str:
    checks = ", ".join(check_name(c) for c in rep["failed_checks"])
    verdict = "walks" if rep["walks"] else f"fails {checks}"
    return (f"from {rep['start_rate']:+.2f}: vx {rep['achieved'][0]:+.3f}, wz {rep['achieved'][2]:+.3f}, "
            f"{rep['falls']}/{rep['envs']} fell; {verdict}")


def main() -> None:
    print("| run | physics | settle backwards in time | settle forwards in time | fell | critic's start | "
          "reference's start (1) |")
    print("|---|---|---|---|---|---|---|")
    for p in sorted(HERE.glob("*_start*.json")):
        d = json.loads(p.read_text())
        fell = sum(not b["stayed_up"] for b in d["basins"])
        print(f"| {p.stem} | {d['physics']} | {_group(d['basins'], True)} | {_group(d['basins'], False)} | "
              f"{fell}/{len(d['basins'])} | {_evaluation(d['critic_choice'])} | {_evaluation(d['reference_rate'])} |")


if __name__ == "__main__":
    main()
