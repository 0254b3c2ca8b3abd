"""How often a command-box policy falls on bench/bench_box.py's map, over several draws of the start states.

``bench_box.py`` maps a policy once: 4 robots at each of the 75 commands of its box's 5 x 3 x 5 grid, from the
reference state at phases drawn with seed 0 (:class:`rl.evaluation.box.HeldCommands`). Issue 26's "no fall inside the
reachable box" is judged on that one draw of 300 robots, where a policy that falls once in a few hundred starts
reads 0, 1 or 2 by chance. This script maps the same policy (``--exported``: the checkpoint ``gaitref train
--select schedule`` or ``box`` exported; ``--checkpoint``: one of the run's; default: the newest) with ``--seeds``
draws (on another box with ``--commands``) and prints, per draw, the commands within both bounds, the vx and yaw
gains, the robots fallen inside the library's reachable box and the commands where any fell, then the falls over
all draws: the fall rate per start.
Deterministic policy, nominal physics, as ``bench_box.py``; seed 0 is ``bench_box.py``'s own map. About 8 s per
draw here.

    python bench/box_fall_rate.py runs/box --exported --seeds 8 --json fall_rate.json
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from policy_args import add_box_option, add_checkpoint_options, box_option, box_run_library, checkpoint_option


def map_draws(env: Any, policy: Any, commands: Any, reach: Any, seeds: int, on_draw: Any = None) -> list[dict]:
    """``policy`` on the map ``commands`` from the start states of seeds 0 .. ``seeds`` - 1: per draw a row of the
    commands within both bounds, the gains, the robots fallen inside the library's reachable box ``reach`` and
    where (``on_draw(row)`` hears each)."""
    import numpy as np

    from rl.evaluation.box import evaluate_map, map_gains

    rows = []
    for seed in range(seeds):
        rep = evaluate_map(env, policy, commands, seed=seed)
        g = map_gains(rep, reach)
        fallen = [(np.round(commands[i], 2).tolist(), int(f)) for i, f in enumerate(rep.falls) if f]
        rows.append({"seed": seed, "within_bounds": g.within_bounds, "points": g.points, "vx_gain": g.vx_gain,
                     "wz_gain": g.wz_gain, "wz_gain_left": g.wz_gain_left, "wz_gain_right": g.wz_gain_right,
                     "falls_in_reachable_box": g.falls_in_reachable_box, "fallen_at": fallen})
        if on_draw is not None:
            on_draw(rows[-1])
    return rows


def draw_line(row: dict) -> str:
    """One line of a :func:`map_draws` row."""
    where = ", ".join(f"({c[0]:+.2f}, {c[1]:+.2f}, {c[2]:+.2f}) x{f}" for c, f in row["fallen_at"]) or "-"
    return (f"seed {row['seed']}: {row['within_bounds']:2d} of {row['points']} within both bounds, gains vx "
            f"{row['vx_gain']:.3f} wz {row['wz_gain']:.3f} (left {row['wz_gain_left']:.3f}, right "
            f"{row['wz_gain_right']:.3f}), robots fallen inside the reachable box "
            f"{row['falls_in_reachable_box']}; fallen at: {where}")


def draws_total(rows: list[dict]) -> dict:
    """The draws' mean commands within both bounds and gains, their falls summed, the draws without a fall."""
    import numpy as np

    return {"within_bounds": float(np.mean([r["within_bounds"] for r in rows])),
            "vx_gain": float(np.mean([r["vx_gain"] for r in rows])),
            "wz_gain": float(np.mean([r["wz_gain"] for r in rows])),
            **{k: float(np.mean([r[k] for r in rows])) for k in ("wz_gain_left", "wz_gain_right")},
            "falls_in_reachable_box": int(sum(r["falls_in_reachable_box"] for r in rows)),
            "draws_without_fall": int(sum(r["falls_in_reachable_box"] == 0 for r in rows))}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run", type=Path, help="a command-box run folder (gaitref train LIB --commands ...)")
    ap.add_argument("--seeds", type=int, default=8, help="draws of the start states: seeds 0 .. N-1 (0: bench_box's)")
    ap.add_argument("--robots", type=int, default=4, help="robots per command (bench_box.py's map: 4)")
    add_checkpoint_options(ap)
    ap.add_argument("--json", type=Path, default=None)
    add_box_option(ap)
    args = ap.parse_args()
    if args.seeds < 1 or args.robots < 1:
        ap.error("--seeds and --robots must be at least 1")
    lib, robot = box_run_library(args.run)
    checkpoint = checkpoint_option(ap, args)
    given = box_option(ap, args.commands, lib)

    from gaitref.atomic import write_json_atomic
    from rl.evaluation.box import command_grid
    from rl.evaluation.policy import evaluation_env
    from rl.runs.folder import run_command_box

    box = given or run_command_box(args.run)
    commands = command_grid(box, (5, 3, 5))
    reach = lib.reachable_box()
    env, policy, _ = evaluation_env(robot, lib, args.run, len(commands) * args.robots, 6.0, checkpoint)
    which = checkpoint.name if checkpoint is not None else "the newest checkpoint"
    on = f" of the box {args.commands}" if given is not None else ""
    print(f"{args.run} ({which}): the 5 x 3 x 5 map{on}, {args.robots} robots per command, {args.seeds} draws of the "
          f"start states; falls counted inside the library's reachable box {reach}")
    rows = map_draws(env, policy, commands, reach, args.seeds, on_draw=lambda r: print(f"  {draw_line(r)}",
                                                                                         flush=True))
    robots = len(commands) * args.robots * args.seeds
    t = draws_total(rows)
    falls, clean, within = t["falls_in_reachable_box"], t["draws_without_fall"], [r["within_bounds"] for r in rows]
    print(f"over {args.seeds} draws: {falls} robots fallen inside the reachable box of {robots} started "
          f"({falls / robots:.2%} of the starts); {clean} of {args.seeds} draws without a fall there; within both "
          f"bounds {min(within)}-{max(within)} (mean {t['within_bounds']:.1f}); gains vx {t['vx_gain']:.3f}, "
          f"wz {t['wz_gain']:.3f} (left turns {t['wz_gain_left']:.3f}, right turns {t['wz_gain_right']:.3f}; means)")
    if args.json is not None:
        write_json_atomic(args.json, {"run": str(args.run), "checkpoint": which, "box": args.commands,
                                      "robots_per_command": args.robots,
                                      "reachable_box": reach, "draws": rows, "robots_started": robots,
                                      "falls_in_reachable_box": falls, "draws_without_fall": clean})


if __name__ == "__main__":
    main()
