"""Which servos a command-box policy drives to their torque-speed envelope, per command and per joint.

A walk that is slower than its command and spends much of its time at the servos' envelope (``gaitref play``'s
``envelope_fraction``: some servo at its torque limit) may be limited by the servos rather than by what it learned.
Which servos, and whether the step or the rhythm gives way, tells what would help: a different posture or reference (a
joint pinned at its limit), or training (servos with torque to spare).

For each command (default: straight at vx* -0.4, -0.3, -0.2, +0.3, +0.5) the run's policy (newest checkpoint,
``--checkpoint``, or ``--exported``: the one ``--select schedule`` chose; deterministic, nominal physics, the run's
solver) holds it for ``--seconds`` with ``--robots`` robots from the reference state; after ``--settle`` s it prints
the achieved vx, the touch-downs per second (both feet; a hop's second touch-down counts too) and each foot's travel
over its swing along x (a stride: twice the step of a walk); the same over the swings at least half as long as the
reference's (steps, not a stance foot's chatter or a hop, the walking criterion's rule), beside what the library's
cycle for the command asks for (in brackets: the achieved vx is about their product over two, so they split a speed
shortfall into rhythm and stride); the base's mean height beside the cycle's (a stance knee that gives under load
lowers it), the share of time each joint is at its envelope (|PD torque| >= 99.9 % of the stall torque, as
:mod:`gaitref.criterion` counts it), and the range of each joint's motion against the library's cycle for the command.
``--json`` writes it. A short simulation: seconds.

    python bench/box_envelope.py runs/box --json box_envelope.json
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from policy_args import box_run_library, exported_checkpoint, held_commands

DEFAULT_COMMANDS = "-0.4,0,0;-0.3,0,0;-0.2,0,0;0.3,0,0;0.5,0,0"


def _steps(contact: np.ndarray, foot_x: np.ndarray, dt: float, min_air: int = 0) -> tuple[float, float, float, float]:
    """From one robot's contacts (T, 2) and the soles' x positions (T, 2): touch-downs per second and the mean
    |travel| [m] of a foot along world x over its swings (a swing runs from a lift-off to the next touch-down), then
    the same over the swings at least ``min_air`` control steps long (steps, not a stance foot's chatter or a hop)."""
    lengths, long_lengths, downs, long_downs = [], [], 0, 0
    for f in range(2):
        c = contact[:, f]
        up_at = None
        for t in range(1, len(c)):
            if c[t - 1] and not c[t]:
                up_at = t
            elif not c[t - 1] and c[t]:
                downs += 1
                if up_at is not None:
                    lengths.append(abs(foot_x[t, f] - foot_x[up_at, f]))
                    if t - up_at >= min_air:
                        long_downs += 1
                        long_lengths.append(lengths[-1])
    seconds = len(contact) * dt

    def mean(x: list[float]) -> float:
        return float(np.mean(x)) if x else float("nan")

    return downs / seconds, mean(lengths), long_downs / seconds, mean(long_lengths)


def reference_steps(lib, command: np.ndarray, reach: str = "box") -> tuple[float, float, float, int]:
    """What the library's cycle for ``command`` (the reference it imitates there, ``reach`` as trained) asks for:
    touch-downs per second (both feet, one each per cycle) and the left foot's travel along the cycle's x over its
    swing [m] (frame 0 is its lift-off), the figures :func:`_steps` gives of the policy, the base's mean height
    over the cycle [m], and the swing's length in frames (one control step each)."""
    ref = lib.reference_commands(np.asarray(command, dtype=float)[None], reach)[0]
    cycle = lib.at(*ref)
    c = cycle.contact[:, 0]
    down = int(np.argmax(c[1:] & ~c[:-1])) + 1  # the left foot's touch-down (it is in the air from frame 0)
    cycle_s = len(c) * lib.dt
    return 2.0 / cycle_s, float(abs(cycle.foot_pos[down, 0, 0] - cycle.foot_pos[0, 0, 0])), \
        float(cycle.base_pos[:, 2].mean()), down


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run", type=Path, help="a command-box run folder (gaitref train LIB --commands ...)")
    ap.add_argument("--commands", default=DEFAULT_COMMANDS, help="'vx,vy,wz;...' [m/s, m/s, rad/s]")
    ap.add_argument("--checkpoint", type=Path, default=None, help="a model_*.pt of the run (default: the newest)")
    ap.add_argument("--exported", action="store_true",
                    help="the checkpoint gaitref train --select schedule, box or gains exported (the run's "
                    "selection.json)")
    ap.add_argument("--robots", type=int, default=4, help="robots per command")
    ap.add_argument("--seconds", type=float, default=8.0)
    ap.add_argument("--settle", type=float, default=2.0, help="seconds left out at the start")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    commands = held_commands(args.commands)
    lib, robot = box_run_library(args.run)
    if args.exported:
        args.checkpoint = exported_checkpoint(args.run)

    from gaitref.criterion import SATURATION
    from rl.evaluation.box import HeldCommands
    from rl.evaluation.policy import evaluation_env

    p, r = len(commands), args.robots
    env, policy, _ = evaluation_env(robot, lib, args.run, p * r, args.seconds, checkpoint=args.checkpoint)
    names = list(robot.joint_names)
    reach = env.cfg.library_reach  # the references the run imitated, for the library's own figures
    imitated = [names[j] for j in env.imitated]
    settle = int(round(args.settle / env.dt))
    vx, sat, q, q_ref, contact, foot_x, height = [], [], [], [], [], [], []
    run = HeldCommands(env, policy, commands, seconds=args.seconds)
    for k in run:
        if k < settle:
            continue
        s = env.last_quantities
        vx.append(s.v_base[:, 0].copy())
        height.append(s.height.copy())
        sat.append(np.abs(s.torque) >= SATURATION * robot.tau_max)
        q.append(s.q.copy())
        q_ref.append(s.q_ref.copy())
        contact.append(s.contact.copy())
        foot_x.append(s.foot_xy[:, :, 0].copy())  # the robots start heading along world x
    alive = run.alive
    vx, sat, q, q_ref = np.array(vx), np.array(sat), np.array(q), np.array(q_ref)
    contact, foot_x, height = np.array(contact), np.array(foot_x), np.array(height)
    rows = []
    print(f"{args.run}: {r} robots per command, {args.seconds:g} s, scored after {args.settle:g} s (nominal physics)")
    for g in range(p):
        ids = np.arange(g * r, (g + 1) * r)
        up = ids[alive[ids]]
        row = {"command": commands[g].tolist(), "falls": int(r - len(up))}
        if len(up):
            ref_hz, ref_travel, ref_height, ref_air = reference_steps(lib, commands[g], reach)
            # a step is a swing of at least half the reference's (the walking criterion's hop rule)
            cad, step, steps_hz, step_travel = zip(*(_steps(contact[:, i], foot_x[:, i], env.dt, (ref_air + 1) // 2)
                                                     for i in up), strict=True)
            share = sat[:, up].mean(axis=(0, 1))
            rng, rng_ref = np.ptp(q[:, up], axis=0).mean(0), np.ptp(q_ref[:, up], axis=0).mean(0)
            row.update(vx=float(vx[:, up].mean()), touchdowns_hz=float(np.mean(cad)),
                       swing_travel_m=float(np.nanmean(step)),
                       steps_hz=float(np.mean(steps_hz)), step_travel_m=float(np.nanmean(step_travel)),
                       reference_touchdowns_hz=ref_hz, reference_swing_travel_m=ref_travel,
                       base_height_m=float(height[:, up].mean()), reference_base_height_m=ref_height,
                       any_at_envelope=float(sat[:, up].any(axis=2).mean()),
                       envelope_share={n: float(share[j]) for j, n in enumerate(names)},
                       range_rad={n: float(rng[c]) for c, n in enumerate(imitated)},
                       reference_range_rad={n: float(rng_ref[c]) for c, n in enumerate(imitated)})
            top = sorted(row["envelope_share"].items(), key=lambda kv: -kv[1])[:4]
            c = commands[g]
            print(f"  ({c[0]:+.2f}, {c[1]:+.2f}, {c[2]:+.2f}) falls {row['falls']}: vx {row['vx']:+.3f} m/s, "
                  f"{row['touchdowns_hz']:.2f} touch-downs/s, swing travel {row['swing_travel_m']:.3f} m; steps "
                  f"{row['steps_hz']:.2f}/s ({ref_hz:.2f}), {row['step_travel_m']:.3f} m each ({ref_travel:.3f}); "
                  f"base {row['base_height_m']:.3f} m ({ref_height:.3f}), some servo at the envelope "
                  f"{row['any_at_envelope']:.0%}; most: " + ", ".join(f"{n} {v:.0%}" for n, v in top))
            for n, _ in top[:2]:
                if n in row["range_rad"]:
                    print(f"      {n}: range {row['range_rad'][n]:.3f} rad (the library's cycle "
                          f"{row['reference_range_rad'][n]:.3f})")
        rows.append(row)
    if args.json is not None:
        from gaitref.atomic import write_json_atomic

        write_json_atomic(args.json, {"run": str(args.run), "checkpoint": str(args.checkpoint or "newest"),
                                      "robots": r, "seconds": args.seconds, "settle_s": args.settle,
                                      "commands": rows})


if __name__ == "__main__":
    main()
