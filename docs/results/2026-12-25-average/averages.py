"""Prints, from bench/selection_heldout.py --average JSON files, each average's figures on the --select probe beside its
members' (the K checkpoints it averages): robots fallen (schedule and 800 starts) and the vx and yaw gains, the
average's minus the members' mean; then the totals. With ``--held-out``, the same on the held-out map (8 draws, 2400
starts): each average's bench/box_fall_rate.py JSON (a folder of them, one per average) beside its members' rows of
an older bench/selection_heldout.py JSON (every checkpoint mapped).

    python averages.py NAME=selection_heldout_avg5.json ...
    python averages.py --held-out NAME=selection_heldout.json:AVERAGES_FOLDER ...
"""

from __future__ import annotations

import json
import sys
from pathlib import Path


def fallen(c: dict) -> int:
    return c["falls"] + c["starts"]["falls"]


def held_out(args: list[str]) -> None:
    """The ``--held-out`` table (module docstring)."""
    print("| run | average | map: fallen of 2400 (members: each) | within both bounds (members' mean) | vx / yaw gain "
          "(members' mean) |\n|---|---|---|---|---|")
    fewer = total = n = 0
    members_total = 0.0
    for name, spec in (a.split("=", 1) for a in args):
        heldout, folder = spec.rsplit(":", 1)
        single = {c["iteration"]: c for c in json.loads(Path(heldout).read_text())["candidates"]}
        for f in sorted(Path(folder).glob("average_*.json"), key=lambda f: int(f.stem.split("_")[1].split("-")[0])):
            d = json.loads(f.read_text())
            first, last = (int(x) for x in f.stem.split("_")[1].split("-"))
            members = [c for it, c in sorted(single.items()) if first <= it <= last]
            k = len(members)
            draws = d["draws"]
            within = sum(r["within_bounds"] for r in draws) / len(draws)
            gx = sum(r["vx_gain"] for r in draws) / len(draws)
            gw = sum(r["wz_gain"] for r in draws) / len(draws)
            m_fallen = sum(c["falls_in_reachable_box"] for c in members) / k
            fewer += d["falls_in_reachable_box"] < m_fallen
            total += d["falls_in_reachable_box"]
            members_total += m_fallen
            n += 1
            print(f"| {name} | {first}-{last} | {d['falls_in_reachable_box']} "
                  f"({', '.join(str(c['falls_in_reachable_box']) for c in members)}) | {within:.1f} "
                  f"({sum(c['within_bounds'] for c in members) / k:.1f}) | {gx:.3f} / {gw:.3f} "
                  f"({sum(c['vx_gain'] for c in members) / k:.3f} / {sum(c['wz_gain'] for c in members) / k:.3f}) |")
    print(f"\n{n} averages on the held-out map: {total} robots fallen in all (their members' means: "
          f"{members_total:.1f}); fewer than their members' mean in {fewer}")


def main() -> None:
    if sys.argv[1:2] == ["--held-out"]:
        return held_out(sys.argv[2:])
    rows = []
    print("| run | average | probe: fallen (members: each) | members' mean fallen | vx gain - members' mean | "
          "yaw gain - members' mean |\n|---|---|---|---|---|---|")
    for name, path in (a.split("=", 1) for a in sys.argv[1:]):
        cands = json.loads(Path(path).read_text())["selection"]["candidates"]
        single = {c["iteration"]: c for c in cands if not c["averaged"]}
        for c in (c for c in cands if c["averaged"]):
            members = [single[i] for i in c["averaged"]]
            mean_fallen = sum(map(fallen, members)) / len(members)
            dx = c["starts"]["vx_gain"] - sum(m["starts"]["vx_gain"] for m in members) / len(members)
            dw = c["starts"]["wz_gain"] - sum(m["starts"]["wz_gain"] for m in members) / len(members)
            rows.append((fallen(c), mean_fallen, dx, dw))
            print(f"| {name} | {c['averaged'][0]}-{c['averaged'][-1]} | {fallen(c)} "
                  f"({', '.join(str(fallen(m)) for m in members)}) | {mean_fallen:.1f} | {dx:+.3f} | {dw:+.3f} |")
    n = len(rows)
    fewer = sum(a < m for a, m, _, _ in rows)
    print(f"\n{n} averages: {sum(r[0] for r in rows)} robots fallen on the probe in all (their members' means: "
          f"{sum(r[1] for r in rows):.1f}); fewer than their members' mean in {fewer}, none fallen in "
          f"{sum(r[0] == 0 for r in rows)}; gains minus the members' mean: vx {min(r[2] for r in rows):+.3f} to "
          f"{max(r[2] for r in rows):+.3f} (mean {sum(r[2] for r in rows) / n:+.3f}), yaw "
          f"{min(r[3] for r in rows):+.3f} to {max(r[3] for r in rows):+.3f} (mean {sum(r[3] for r in rows) / n:+.3f})")


if __name__ == "__main__":
    main()
