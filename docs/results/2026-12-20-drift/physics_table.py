"""Each run's last policy in the training physics beside play's physics, from a results folder's files.

    python physics_table.py FOLDER

reads ``FOLDER/*_bench.json`` (bench_learning's 20 s evaluation, 16 robots), ``*_play.json`` (``gaitref play``,
1 robot, 20 s) and ``*_s2s.json`` (``gaitref eval --sim-to-sim``, 16 robots, 20 s) and prints a Markdown table.
"""

from __future__ import annotations

import json
import pathlib
import sys


def cells(w: dict) -> str:
    vx, vy, wz = w["achieved"]
    verdict = "walks" if w["walks"] else "fails " + "; ".join(w["failed_checks"])
    return (f"vx {vx:+.3f} vy {vy:+.3f} wz {wz:+.3f}; hops {w['hop_rate_hz']:.2f}/s; sliding "
            f"{w['stance_slip_mps'] * 100:.1f} cm/s; {verdict}")


def main(folder: pathlib.Path) -> None:
    print("| run | samples | training physics (16 robots, 20 s) | play's physics (1 robot, 20 s) | "
          "play's physics (16 robots, 20 s) |")
    print("|---|---|---|---|---|")
    for p in sorted(folder.glob("*_bench.json")):
        b = json.loads(p.read_text())
        play = p.with_name(p.name.replace("_bench.json", "_play.json"))
        s2s = p.with_name(p.name.replace("_bench.json", "_s2s.json"))
        w = json.loads(play.read_text())["walk"] if play.exists() else None
        w16 = json.loads(s2s.read_text()) if s2s.exists() else None
        print(f"| {p.name[:-11]} | {b['samples'] / 1e6:.2f} M | {cells(b['eval_20s'])} | "
              f"{cells(w) if w else 'not run'} | {cells(w16) if w16 else 'not run'} |")


if __name__ == "__main__":
    main(pathlib.Path(sys.argv[1]))
