"""Does a command-box run's checkpoint selection pick the checkpoint that does best on the held-out map?

``gaitref train --select box`` or ``gains`` (``rl.evaluation.selection``) chooses among a run's later checkpoints by
its own probe: the run's default schedule and 800 starts at commands drawn across the box (seeds 1000 on). Issue 26
judges the policy on another set: ``bench_box.py``'s 5 x 3 x 5 map of the box, over ``box_fall_rate.py``'s draws of
the start states (seeds 0 .. N-1): >= 60 of 75 commands within both bounds, vx and yaw gains within 0.9-1.1, no fall
inside the library's reachable box. This script scores every candidate checkpoint both ways and prints, per
checkpoint, the probe's figures (falls, gains, tracking error) beside the held-out map's (within both bounds,
gains, falls over all draws, and whether it meets all three), then the checkpoint each selection rule picks
(``box``, ``gains``) and how it does on the map. With ``--average K`` the candidates are also the averages of every K
consecutive later checkpoints (``gaitref train --select-average K``, ``rl/runs/average.py``); ``--only-picks`` maps only
the candidates the rules pick. Deterministic policy, nominal physics; about 30 s per candidate for the probe and 8 s
per draw here (a run's nine candidates, 8 draws: about 14 minutes). Run it alone.

    python bench/selection_heldout.py runs/box --seeds 8 --json selection_heldout.json
"""

from __future__ import annotations

import argparse
from pathlib import Path

from box_fall_rate import draws_total, map_draws
from policy_args import box_run_library

#: Issue 26's command-box target on the map: commands within both bounds (its gain band:
#: :data:`rl.evaluation.selection.GAIN_BAND`).
WITHIN_TARGET = 60


def meets(total: dict) -> bool:
    """Whether a :func:`box_fall_rate.draws_total` meets issue 26's three command-box targets."""
    from rl.evaluation.selection import GAIN_BAND

    lo, hi = GAIN_BAND
    return (total["within_bounds"] >= WITHIN_TARGET and lo <= total["vx_gain"] <= hi and lo <= total["wz_gain"] <= hi
            and total["falls_in_reachable_box"] == 0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run", type=Path, help="a command-box run folder (gaitref train LIB --commands ...)")
    ap.add_argument("--seeds", type=int, default=8, help="held-out draws of the map's start states: seeds 0 .. N-1")
    ap.add_argument("--robots", type=int, default=4, help="robots per map command (bench_box.py's map: 4)")
    ap.add_argument("--probe-commands", type=int, default=100,
                    help="the starts probe's commands (gaitref train --select's: 100; fewer for a quick look)")
    ap.add_argument("--average", type=int, default=1, metavar="K",
                    help="also the averages of every K consecutive later checkpoints (gaitref train --select-average)")
    ap.add_argument("--only-picks", action="store_true", help="map only the candidates box and gains pick")
    ap.add_argument("--json", type=Path, default=None, help="write every candidate's figures to this JSON file")
    args = ap.parse_args()
    if min(args.seeds, args.robots, args.probe_commands, args.average) < 1:
        ap.error("--seeds, --robots, --probe-commands and --average must be at least 1")
    lib, robot = box_run_library(args.run)

    from gaitref.atomic import write_json_atomic
    from rl.evaluation.box import command_grid
    from rl.evaluation.policy import evaluation_env, load_policy
    from rl.evaluation.selection import GAIN_BAND, RANKS, StartsProbe, select_checkpoint
    from rl.runs.folder import run_command_box

    print(f"{args.run}: the probe of --select box / gains on every later checkpoint", flush=True)
    sel = select_checkpoint(robot, lib, args.run, mode="gains", probe=StartsProbe(commands=args.probe_commands),
                            average=args.average, on_candidate=lambda c: print(f"  {c.line()}", flush=True))
    picks = {mode: min(sel.candidates, key=key).checkpoint for mode, (key, _) in RANKS.items()}
    commands = command_grid(run_command_box(args.run), (5, 3, 5))
    reach = lib.reachable_box()
    env, _, cfg = evaluation_env(robot, lib, args.run, len(commands) * args.robots, 6.0)
    started = len(commands) * args.robots * args.seeds
    print(f"the held-out map: {len(commands)} commands x {args.robots} robots, {args.seeds} draws (seeds 0 .. "
          f"{args.seeds - 1})", flush=True)
    rows = []
    for c in sel.candidates:
        if args.only_picks and c.checkpoint not in picks.values():
            continue
        policy = load_policy(args.run, env, cfg, args.run / "checkpoints" / c.checkpoint)
        total = draws_total(map_draws(env, policy, commands, reach, args.seeds))
        rows.append({"iteration": c.iteration, "checkpoint": c.checkpoint, "averaged": list(c.averaged),
                     "probe_falls": c.falls + c.starts.falls,
                     "probe_vx_gain": c.starts.vx_gain, "probe_wz_gain": c.starts.wz_gain,
                     "probe_tracking_error": c.starts.tracking_error, **total, "meets": meets(total)})
        r = rows[-1]
        print(f"  {c.name:>16}: probe {r['probe_falls']} fallen, gains {r['probe_vx_gain']:.3f} / "
              f"{r['probe_wz_gain']:.3f} | map {r['within_bounds']:.1f} within, gains {r['vx_gain']:.3f} / "
              f"{r['wz_gain']:.3f}, {r['falls_in_reachable_box']} fallen of {started}"
              f"{'  meets all three' if r['meets'] else ''}", flush=True)
    by_name = {r["checkpoint"]: r for r in rows}
    for mode, name in picks.items():
        r = by_name[name]
        print(f"--select {mode} picks {name}: map {r['within_bounds']:.1f} within, gains {r['vx_gain']:.3f} / "
              f"{r['wz_gain']:.3f}, {r['falls_in_reachable_box']} fallen: "
              f"{'meets all three' if r['meets'] else 'misses'}")
    met = [r["checkpoint"] for r in rows if r["meets"]]
    print(f"candidates meeting all three on the map: {', '.join(map(str, met)) or 'none'} of {len(rows)}")
    if args.json is not None:
        write_json_atomic(args.json, {"run": str(args.run), "seeds": args.seeds, "robots_per_command": args.robots,
                                      "average": args.average,
                                      "robots_started": started, "targets": {
            "within_bounds": WITHIN_TARGET, "gain_band": list(GAIN_BAND), "falls": 0}, "picks": picks,
            "candidates": rows, "selection": sel.to_dict()})


if __name__ == "__main__":
    main()
