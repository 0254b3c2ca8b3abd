"""Prints the table of bench/selection_heldout.py's JSON files: per run and candidate checkpoint, the probe's falls and
gains (what --select box and gains see) beside the held-out map's (8 draws), which checkpoint each rule picks, and
whether any candidate meets issue 26's three box targets. A candidate is a checkpoint or (``--average K``, newer files)
the average of K consecutive ones.

    python heldout_table.py NAME=selection_heldout.json ...
"""

from __future__ import annotations

import json
import sys
from pathlib import Path


def read_runs(args: list[str]) -> list[tuple[str, dict]]:
    """``(name, selection_heldout.json's content)`` of each ``NAME=PATH`` argument."""
    return [(name, json.loads(Path(path).read_text())) for name, path in (a.split("=", 1) for a in args)]


def ident(c: dict) -> int | str:
    """What a file's ``picks`` name a candidate by: its file (newer files) or its iteration (older ones)."""
    return c.get("checkpoint", c["iteration"])


def label(c: dict) -> str:
    """A candidate's name in the tables: its iteration, or ``average A-B`` for an average."""
    a = c.get("averaged") or []
    return f"average {a[0]}-{a[-1]}" if a else str(c["iteration"])


def main() -> None:
    runs = read_runs(sys.argv[1:])
    header = ("run", "checkpoint", "probe: fallen of 800 (+ schedule)", "probe gains vx / yaw",
              "map: within both bounds (mean of 8)", "map gains vx / yaw", "map: fallen of 2400", "meets all three",
              "picked by")
    print("| " + " | ".join(header) + " |\n" + "|---" * len(header) + "|")
    for name, d in runs:
        by: dict[int | str, list[str]] = {}
        for mode, it in d["picks"].items():
            by.setdefault(it, []).append(f"`{mode}`")
        for c in d["candidates"]:
            print(f"| {name} | {label(c)} | {c['probe_falls']} | {c['probe_vx_gain']:.3f} / "
                  f"{c['probe_wz_gain']:.3f} | {c['within_bounds']:.1f} | {c['vx_gain']:.3f} / {c['wz_gain']:.3f} | "
                  f"{c['falls_in_reachable_box']} | {'**yes**' if c['meets'] else 'no'} | "
                  f"{', '.join(by.get(ident(c), [])) or ''} |")
    print()
    for name, d in runs:
        cs = d["candidates"]
        met = [label(c) for c in cs if c["meets"]]
        free = [c for c in cs if c["falls_in_reachable_box"] == 0]
        best_free = max(free, key=lambda c: min(c["vx_gain"], c["wz_gain"]), default=None)
        line = (f"{name}: {len(cs)} candidates, {len(met)} meet all three ({', '.join(map(str, met)) or 'none'}); "
                f"{len(free)} without a fall on the map")
        if best_free is not None:
            line += (f", of them the highest lower gain {label(best_free)} (gains {best_free['vx_gain']:.3f} / "
                     f"{best_free['wz_gain']:.3f})")
        print(line)
    every = [c for _, d in runs for c in d["candidates"]]
    clean = [c for c in every if c["probe_falls"] == 0]
    fell = [c for c in every if c["probe_falls"]]
    print(f"of the {len(clean)} candidates without a probe fall, {sum(c['falls_in_reachable_box'] == 0 for c in clean)}"
          f" have none on the map (falls there: {', '.join(str(c['falls_in_reachable_box']) for c in clean)}); of the "
          f"{len(fell)} with one, {sum(c['falls_in_reachable_box'] == 0 for c in fell)}")
    for axis, probe, mapped in (("vx", "probe_vx_gain", "vx_gain"), ("yaw", "probe_wz_gain", "wz_gain")):
        d = [c[probe] - c[mapped] for c in every]
        print(f"the probe's {axis} gain minus the map's, over the {len(d)} candidates: mean {sum(d) / len(d):+.3f}, "
              f"largest |difference| {max(abs(x) for x in d):.3f}")


if __name__ == "__main__":
    main()
