"""How far a command-box policy is from its left/right mirror, and how much better it turns to one side.

A biped's task is mirror-symmetric: the mirror of a state (rl/env/symmetry.py) is a state, and the mirror of a
good action there is a good action in the mirrored state. A policy trained without the mirror need not keep it,
and a box policy that does not keeps one turn better than the other. This script holds each of the map's 75
commands (4 robots each, bench_box.py's map, seed 0) for ``--seconds`` and, every 10th control step, compares the
policy's mean action on the mirrored observation with the mirror of its mean action
(:func:`rl.env.symmetry.mirror_gap`, rsl-rl's mirror loss per joint), on the same roll-out that maps it. It prints
the gap per joint and over the imitated joints (the legs) and the others, then the map's yaw gain over the left
turns (wz* > 0) and the right turns (wz* < 0) alone (:class:`rl.evaluation.box.MapGains`). Deterministic, nominal
physics; about 20 s.

    python bench/mirror_gap.py runs/box --exported --json mirror_gap.json
"""

from __future__ import annotations

import argparse
from pathlib import Path

from policy_args import add_checkpoint_options, box_run_library, checkpoint_option


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run", type=Path, help="a command-box run folder (gaitref train LIB --commands ...)")
    add_checkpoint_options(ap)
    ap.add_argument("--seconds", type=float, default=6.0, help="how long each command is held [s]")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    checkpoint = checkpoint_option(ap, args)
    if not 0.5 <= args.seconds <= 60:
        ap.error("--seconds must be within 0.5-60")
    lib, robot = box_run_library(args.run)

    import numpy as np

    from gaitref.atomic import write_json_atomic
    from rl.env.symmetry import Mirror, mirror_gap
    from rl.evaluation.box import command_grid, evaluate_map, map_gains
    from rl.evaluation.policy import evaluation_env
    from rl.runs.folder import run_command_box

    robots = 4
    commands = command_grid(run_command_box(args.run), (5, 3, 5))
    env, policy, _ = evaluation_env(robot, lib, args.run, len(commands) * robots, args.seconds, checkpoint)
    mirror = Mirror(env)
    gaps = []

    def on_step(k: int) -> None:
        if k % 10 == 0:
            gaps.append(mirror_gap(policy, mirror, env.get_observations()))

    g = map_gains(evaluate_map(env, policy, commands, seconds=args.seconds, seed=0, on_step=on_step),
                  lib.reachable_box())
    gap = np.mean(gaps, axis=0)[: robot.nj]
    imitated = np.zeros(robot.nj, dtype=bool)
    imitated[env.imitated] = True
    which = checkpoint.name if checkpoint is not None else "the newest checkpoint"
    print(f"{args.run} ({which}): the policy against its mirror over the 5 x 3 x 5 map, {robots} robots per command, "
          f"{args.seconds:g} s")
    for j, (name, v) in enumerate(zip(robot.joint_names, gap, strict=True)):
        print(f"  {name:24s} {v:.4f}{'' if imitated[j] else '  (not imitated)'}")
    print(f"mirror gap (mean squared, action units): {gap.mean():.4f} over all joints, {gap[imitated].mean():.4f} "
          f"over the imitated, {gap[~imitated].mean() if (~imitated).any() else float('nan'):.4f} over the others; "
          f"the map's yaw gain {g.wz_gain:.3f}: left turns {g.wz_gain_left:.3f}, right turns {g.wz_gain_right:.3f}")
    if args.json is not None:
        write_json_atomic(args.json, {"run": str(args.run), "checkpoint": which, "seconds": args.seconds,
                                      "robots_per_command": robots,
                                      "gap_per_joint": dict(zip(robot.joint_names, gap.tolist(), strict=True)),
                                      "gap_all": float(gap.mean()), "gap_imitated": float(gap[imitated].mean()),
                                      "wz_gain": g.wz_gain, "wz_gain_left": g.wz_gain_left,
                                      "wz_gain_right": g.wz_gain_right})


if __name__ == "__main__":
    main()
