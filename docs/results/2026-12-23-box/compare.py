"""Print the command-box runs side by side from their `bench/bench_box.py --json` files.

    python docs/results/2026-12-23-box/compare.py NAME=BOX.json [NAME=BOX.json ...]
    python docs/results/2026-12-23-box/compare.py --turn NAME=BOX_TURN.json [...]   # bench/box_turn.py's files
    python docs/results/2026-12-23-box/compare.py --lateral NAME=BOX.json [...]     # the map's sideways commands
    python docs/results/2026-12-23-box/compare.py --rows NAME=BOX.json [...]        # the map's vx per commanded vx
    python docs/results/2026-12-23-box/compare.py --ceiling NAME_vxVX.json [...]    # gaitref play --json files
    python docs/results/2026-12-23-box/compare.py --envelope NAME=ENVELOPE.json [...]  # bench/box_envelope.py's files
    python docs/results/2026-12-23-box/compare.py --box vx=LO:HI,vy=LO:HI,wz=LO:HI NAME=BOX.json [...]

Per run: the last checkpoint's samples and training minutes, issue 26's map figures (`rl.evaluation.box.map_gains`:
the vx and yaw gains over the map's commands inside the library's reachable box with |command| >= 0.2, the commands
within both bounds without a fall, the robots fallen inside the reachable box), the mean map errors, the 60 s
schedule's errors and falls, and the map's left/right asymmetry in yaw: for each command c = (vx, vy, wz) and its
mirror (vx, -vy, -wz) (both on the map, all robots up), the even part (wz(c) + wz(mirror)) / 2 is yaw the policy adds
whatever the side (a mirror-symmetric policy has none); its mean absolute value, and the yaw gain of the odd part
(wz(c) - wz(mirror)) / 2 alone (what the gain would be without the asymmetry).
An argument without `=` is a results folder: it stands for each of its run folders that holds a box.json, in name
order (the main table: its 6.2 M and 8.6 M checkpoints' box_at250.json and box_at350.json where present, then
box.json in bold, after box_selected.json, `bench_box.py --select`'s map of the checkpoint the held-out schedule
chooses, which is in bold instead where the run exported it (`gaitref train --select schedule`, selection.json);
`--lateral` box.json; `--turn` box_turn.json; `--rows` box_selected.json where present, then box.json).
`--box`: the main table with the gains and the falls "inside the reachable box" taken over this box for every file
instead of each file's own library's reachable box (to set runs on libraries of different reach side by side).
`--lateral`: per run, the map's vy gain (mean achieved / commanded vy over its commands with |vy*| >= 0.1 where a
robot stayed up) and the robots fallen at those commands against those fallen at vy* = 0.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from rl.evaluation.box import MapReport, map_gains


def yaw_asymmetry(m: dict, *, min_command: float = 0.2) -> tuple[float, float]:
    """(mean |even yaw| [rad/s], odd-part yaw gain) over the map's mirror pairs; see the module's docstring."""
    cmd, ach = np.array(m["commands"], float), np.array(m["achieved"], float)
    key = {tuple(np.round(c, 3)): i for i, c in enumerate(cmd)}
    even, gains = [], []
    for i, c in enumerate(cmd):
        j = key.get(tuple(np.round([c[0], -c[1], -c[2]], 3)))
        if j is None or not (np.isfinite(ach[i, 2]) and np.isfinite(ach[j, 2])):
            continue
        even.append(abs(ach[i, 2] + ach[j, 2]) / 2)
        if abs(c[2]) >= min_command - 1e-9:
            gains.append((ach[i, 2] - ach[j, 2]) / 2 / c[2])
    return float(np.mean(even)), float(np.mean(gains))


def turn_table(args: list[str]) -> None:
    """The table of `bench/box_turn.py --json` files: per run and command, where the turn is lost."""
    print("| run | command | base wz | foot wz | swing | stance | knee-yaw range (reference) | knee-yaw target range "
          "| wz sway (std) | fine yaw kernel: collected / at the mean |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for arg in args:
        name, _, path = arg.partition("=")
        d = json.loads(Path(path).read_text())
        name += " (with noise)" if d.get("with_noise") else ""
        for row in d["commands"]:
            c = row["command"]
            cmd = f"({c[0]:g}, {c[1]:g}, {c[2]:+g})" if c[2] else f"({c[0]:g}, {c[1]:g}, 0)"
            if "base_wz" not in row:
                print(f"| {name} | {cmd} | all {row['falls']} fell | | | | ({row['yaw_joint_range_ref']:.3f}) | | | |")
                continue
            target = f"{row['yaw_target_range']:.3f}" if "yaw_target_range" in row else "not recorded"
            sway = (f"{row['wz_sway']:.3f} | {row['fine_wz_kernel']:.3f} / {row['fine_wz_kernel_at_mean']:.3f}"
                    if "wz_sway" in row else "not recorded | not recorded")
            print(f"| {name} | {cmd} | {row['base_wz']:+.3f} | {row['foot_wz']:+.3f} | {row['swing_wz']:+.3f} "
                  f"| {row['stance_wz']:+.3f} | {row['yaw_joint_range']:.3f} ({row['yaw_joint_range_ref']:.3f}) "
                  f"| {target} | {sway} |")


def lateral_table(args: list[str], *, min_vy: float = 0.1) -> None:
    """The sideways commands of `bench/bench_box.py --json` files' maps: vy gain and where the robots fell."""
    print(f"| run | vy gain, abs(vy*) >= {min_vy:g} | robots fallen at abs(vy*) >= {min_vy:g} "
          "| robots fallen at vy* = 0 |")
    print("|---|---|---|---|")
    for arg in args:
        name, _, path = arg.partition("=")
        m = json.loads(Path(path).read_text())["map"]
        cmd, ach, falls = np.array(m["commands"], float), np.array(m["achieved"], float), np.array(m["falls"])
        side = np.abs(cmd[:, 1]) >= min_vy - 1e-9
        use = side & np.isfinite(ach[:, 1])
        print(f"| {name} | {np.mean(ach[use, 1] / cmd[use, 1]):.2f} | {falls[side].sum()} "
              f"| {falls[np.abs(cmd[:, 1]) < 1e-9].sum()} |")


def rows_table(args: list[str], *, top: float = 0.5) -> None:
    """The map's mean achieved vx per commanded vx (over its commands at each), and its misses at vx* = ``top``
    (beyond the library's reachable box on the issue's box) and elsewhere."""
    from rl.evaluation.box import within_bounds_mask

    print(f"| run | achieved vx at vx* = -0.3 / -0.1 / +0.1 / +0.3 / +{top:g} (mean over the map's 15 commands each) "
          f"| map commands missed at vx* = +{top:g} | missed elsewhere |")
    print("|---|---|---|---|")
    for arg in args:
        name, _, path = arg.partition("=")
        m = json.loads(Path(path).read_text())["map"]
        c, a = np.array(m["commands"], float), np.array(m["achieved"], float)
        ok = within_bounds_mask(MapReport(**m))
        at_top = np.isclose(c[:, 0], top)
        row = " / ".join(f"{np.nanmean(a[np.isclose(c[:, 0], v), 0]):+.3f}" for v in sorted(set(np.round(c[:, 0], 3))))
        print(f"| {name} | {row} | {int((~ok & at_top).sum())} of {int(at_top.sum())} "
              f"| {int((~ok & ~at_top).sum())} of {int((~at_top).sum())} |")


def ceiling_table(paths: list[str]) -> None:
    """The speed ceiling in `play`'s physics: `gaitref play RUN --command VX,0,0 --json NAME_vxVX.json` files
    (``docs/results/2026-12-24-widebox/ceiling.sh``), their achieved vx, cadence, step and time at the envelope."""
    import re

    print("| run | vx* | achieved vx | steps/s (reference 3.33) | step length [m] | double support | at the envelope "
          "| walks |")
    print("|---|---|---|---|---|---|---|---|")
    for f in paths:
        n, vx = re.fullmatch(r"(.+)_vx(-?[0-9.]+)\.json", Path(f).name).groups()
        w = json.loads(Path(f).read_text())["walk"]
        v, hz = w["achieved"][0], w["step_frequency_hz"]
        print(f"| {n} | {vx} | {v:+.3f} | {hz:.2f} | {v / hz if hz else float('nan'):.3f} | "
              f"{w['double_support_fraction']:.2f} | {w['envelope_fraction']:.2f} | "
              f"{'yes' if w['walks'] else 'no: ' + '; '.join(w['failed_checks'])} |")


def envelope_table(args: list[str], *, top: int = 3) -> None:
    """`bench/box_envelope.py --json` files: per run and command, the achieved vx, touch-downs, swing travel (and,
    where the file holds them, the same over the steps alone, the library cycle's in brackets), the time some servo
    is at its envelope, and the ``top`` joints most often there."""
    print("| run | command | achieved vx | touch-downs/s | swing travel [m] | some servo at the envelope "
          f"| the {top} joints most at it |")
    print("|---|---|---|---|---|---|---|")
    for arg in args:
        name, _, path = arg.partition("=")
        for row in json.loads(Path(path).read_text())["commands"]:
            c = ", ".join(f"{x:+.2f}" for x in row["command"])
            if "vx" not in row:
                print(f"| {name} | ({c}) | all fell | | | | |")
                continue
            most = sorted(row["envelope_share"].items(), key=lambda kv: -kv[1])[:top]
            hz, travel = f"{row['touchdowns_hz']:.2f}", f"{row['swing_travel_m']:.3f}"
            if "steps_hz" in row:  # files since 2026-12-24 evening: the steps alone, the library cycle's in brackets
                hz += f"; steps {row['steps_hz']:.2f} ({row['reference_touchdowns_hz']:.2f})"
                travel += f"; steps {row['step_travel_m']:.3f} ({row['reference_swing_travel_m']:.3f})"
            print(f"| {name} | ({c}) | {row['vx']:+.3f} | {hz} | {travel} "
                  f"| {row['any_at_envelope']:.0%} | {', '.join(f'{n} {v:.0%}' for n, v in most)} |")


def _final_rows(run: Path) -> list[str]:
    """NAME=FILE of a run folder's selected and newest maps, the exported policy's in bold: the newest, unless the
    run was trained with --select schedule (selection.json), which exports the selected (box_selected.json, or
    box.json where the selection chose the newest)."""
    n, newest, selected = run.name, run / "box.json", run / "box_selected.json"
    if not (run / "selection.json").is_file():
        return ([f"{n} selected={selected}"] if selected.is_file() else []) + [f"**{n}**={newest}"]
    if selected.is_file():
        return [f"**{n} selected (exported)**={selected}", f"{n} newest={newest}"]
    chosen = json.loads((run / "selection.json").read_text())["iteration"]
    last = json.loads(newest.read_text())["curve"][-1]["iteration"]
    return [f"**{n} (exported; selected: the newest)**={newest}" if chosen == last else f"{n} newest={newest}"]


def expand(args: list[str], table: str) -> list[str]:
    """``args`` with each results folder (an argument without ``=``) replaced by NAME=FILE for its run folders."""
    out = []
    for arg in args:
        if "=" in arg:
            out.append(arg)
            continue
        for run in sorted(d for d in Path(arg).iterdir() if (d / "box.json").is_file()):
            n = run.name
            if table == "turn":
                out.append(f"{n}={run / 'box_turn.json'}")
            elif table == "lateral":
                out.append(f"{n}={run / 'box.json'}")
            elif table == "rows":
                out += [f"{n} selected={run / 'box_selected.json'}"] if (run / "box_selected.json").is_file() else []
                out.append(f"{n}={run / 'box.json'}")
            else:
                out += [f"{n} at {at}={run / f}" for at, f in (("6.2 M", "box_at250.json"), ("8.6 M", "box_at350.json"))
                        if (run / f).is_file()]
                out += _final_rows(run)
    return out


def parse_box_text(text: str) -> dict[str, tuple[float, float]]:
    """``vx=-0.4:0.4,vy=-0.15:0.15,wz=-1:1`` -> {axis: (lo, hi)} (``gaitref train --commands``'s parser); all
    three axes."""
    from gaitref.errors import GaitrefError
    from rl.env.commands import parse_box

    if sorted(part.partition("=")[0].strip() for part in text.split(",")) != ["vx", "vy", "wz"]:
        raise SystemExit(f"--box {text!r}: give vx=LO:HI,vy=LO:HI,wz=LO:HI")
    try:
        return dict(zip(("vx", "vy", "wz"), parse_box(text), strict=True))
    except GaitrefError as e:
        raise SystemExit(f"--box {text!r}: {e}") from None


def main() -> None:
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    if sys.argv[1] == "--turn":
        return turn_table(expand(sys.argv[2:], "turn"))
    if sys.argv[1] == "--lateral":
        return lateral_table(expand(sys.argv[2:], "lateral"))
    if sys.argv[1] == "--rows":
        return rows_table(expand(sys.argv[2:], "rows"))
    if sys.argv[1] == "--ceiling":
        return ceiling_table(sys.argv[2:])
    if sys.argv[1] == "--envelope":
        return envelope_table(sys.argv[2:])
    args, box = sys.argv[1:], None
    if args[0] == "--box":
        box = parse_box_text(args[1])
        args = args[2:]
    print("| run | samples | minutes | vx gain | yaw gain | within both bounds | commands with a fall | robots fallen "
          "inside the reachable box | map error vx / wz | schedule error vx / wz, falls | mean even yaw | odd-part yaw "
          "gain |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for arg in expand(args, "box"):
        name, _, path = arg.partition("=")
        d = json.loads(Path(path).read_text())
        m, s = d["map"], d["schedule"]
        # the mapped checkpoint: the newest, or the one --select chose (bench_box.py's mapped_iteration)
        last = next((r for r in d["curve"] if r["iteration"] == d.get("mapped_iteration")), d["curve"][-1])
        g = map_gains(MapReport(**m), box or {k: tuple(v) for k, v in d["reachable_box"].items()})
        err = np.nanmean(np.array(m["abs_error"], float), axis=0)
        even, odd_gain = yaw_asymmetry(m)
        falls = int(np.sum(np.array(m["falls"]) > 0))
        print(f"| {name} | {last['samples'] / 1e6:.1f} M | {last['wall_min']:.1f} | {g.vx_gain:.2f} | {g.wz_gain:.2f} "
              f"| {g.within_bounds} of {g.points} | {falls} | {g.falls_in_reachable_box} | {err[0]:.3f} / {err[2]:.3f} "
              f"| {s['mean_abs_error'][0]:.3f} / {s['mean_abs_error'][2]:.3f}, {s['falls']} of {s['envs']} "
              f"| {even:.3f} | {odd_gain:.2f} |")


if __name__ == "__main__":
    main()
