"""When and how a command-box policy falls on the map of bench/bench_box.py: the fall times and the legs' contact.

The run's policy (newest checkpoint, deterministic, nominal physics) holds each command of the same 5 x 3 x 5 map of
its box (or ``--commands``'s) as ``bench/bench_box.py`` (``rl.evaluation.box.command_grid``, the same seed),
``--robots`` robots each, for ``--seconds``, from the reference state. For every command it prints the robots that
fell and when, the share of the control steps in which the two legs touch each other (MuJoCo's contacts between a
left-leg and a right-leg geom, :func:`gaitref.simulation.scene.legs_overlap_now_m`, replayed from the recorded
states) while the robot is up, and the smallest sideways gap between the soles (left minus right, along the base's
heading, mean over the robots); for every fallen robot, the legs' contact over its last second ('x' a step with the
legs touching, '.' without). ``--json`` writes it. A minute of simulation.

    python bench/box_falls.py runs/box --json box_falls.json
"""

from __future__ import annotations

import argparse
from pathlib import Path

from policy_args import add_box_option, box_option


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run", type=Path, help="a command-box run folder (gaitref train LIB --commands ...)")
    ap.add_argument("--robots", type=int, default=4, help="robots per command (bench_box.py's map: 4)")
    ap.add_argument("--seconds", type=float, default=6.0)
    ap.add_argument("--json", type=Path, default=None)
    add_box_option(ap)
    args = ap.parse_args()
    if not (args.run / "library.npz").is_file():
        raise SystemExit(f"{args.run}: no library.npz: not a command-box run folder (gaitref train LIB --commands ...)")

    import mujoco
    import numpy as np

    from gaitref.atomic import write_json_atomic
    from gaitref.authoring.library import load_with_robot
    from gaitref.rotations import yaw_of_quat_wxyz
    from gaitref.simulation.scene import legs_overlap_now_m
    from rl.evaluation.box import HeldCommands, command_grid
    from rl.evaluation.policy import evaluation_env
    from rl.runs.folder import run_command_box

    lib, robot = load_with_robot(args.run / "library.npz")
    box = box_option(ap, args.commands, lib) or run_command_box(args.run)
    commands = command_grid(box, (5, 3, 5))
    r = args.robots
    env, policy, _ = evaluation_env(robot, lib, args.run, len(commands) * r, args.seconds)
    run = HeldCommands(env, policy, commands, seconds=args.seconds)
    qpos, fall_step = [], np.full(env.num_envs, -1)
    for k in run:
        qpos.append(env._qpos.copy())
        fall_step[(fall_step < 0) & ~run.alive] = k
    qpos = np.array(qpos)  # (T, N, nq)
    T = len(qpos)
    model, data = env.model, mujoco.MjData(env.model)
    sole = env.index.sole_site  # left, right

    def touching(k: int, i: int) -> bool:
        data.qpos[:] = qpos[k, i]
        mujoco.mj_forward(model, data)
        return legs_overlap_now_m(model, data) > 0.0

    def sideways_gap(k: int, i: int) -> float:
        data.qpos[:] = qpos[k, i]
        mujoco.mj_kinematics(model, data)
        yaw = yaw_of_quat_wxyz(qpos[k, i, 3:7])
        d = data.site_xpos[sole[0]] - data.site_xpos[sole[1]]
        return float(-np.sin(yaw) * d[0] + np.cos(yaw) * d[1])

    rows = []
    print(f"{args.run}: {r} robots per command, {args.seconds:g} s from the reference state; legs touching: share "
          "of the steps while up; gap: the soles' smallest sideways distance [m], mean over the robots")
    print(f"{'command (vx, vy, wz)':>22} {'falls':>5} {'fall times [s]':>20} {'legs touching':>13} {'gap':>6}")
    for g, c in enumerate(commands):
        ids = range(g * r, (g + 1) * r)
        up_to = {i: (fall_step[i] if fall_step[i] >= 0 else T) for i in ids}
        share = np.mean([np.mean([touching(k, i) for k in range(0, up_to[i], 2)]) if up_to[i] else 0.0 for i in ids])
        gap = float(np.mean([min(sideways_gap(k, i) for k in range(0, up_to[i], 2)) for i in ids if up_to[i]]))
        times = [round(float(fall_step[i] * env.dt), 2) for i in ids if fall_step[i] >= 0]
        rows.append({"command": c.tolist(), "falls": len(times), "fall_times_s": times,
                     "legs_touching_share": float(share), "min_sideways_gap_m": gap})
        print(f"  ({c[0]:+.2f}, {c[1]:+.2f}, {c[2]:+.2f}) {len(times):5d} {','.join(map(str, times)):>20} "
              f"{share:13.3f} {gap:6.3f}")
    fallen = []
    for i in np.flatnonzero(fall_step >= 0):
        k0 = max(0, int(fall_step[i]) - int(round(1.0 / env.dt)))
        trace = "".join("x" if touching(k, i) else "." for k in range(k0, int(fall_step[i])))
        fallen.append({"command": commands[i // r].tolist(), "robot": int(i),
                       "fall_time_s": float(fall_step[i] * env.dt), "legs_touching_last_second": trace})
        c = commands[i // r]
        print(f"  robot {i:3d} at ({c[0]:+.2f}, {c[1]:+.2f}, {c[2]:+.2f}) fell at {fall_step[i] * env.dt:.2f} s; "
              f"legs over its last second: {trace}")
    n = len(fallen)
    early = sum(f["fall_time_s"] <= 2.0 for f in fallen)
    touched = sum("x" in f["legs_touching_last_second"] for f in fallen)
    print(f"{n} robots fell: {early} within 2 s of the start, {touched} with the legs touching in their last second")
    if args.json is not None:
        write_json_atomic(args.json, {"run": str(args.run), "robots": r, "seconds": args.seconds, "commands": rows,
                                      "fallen": fallen})


if __name__ == "__main__":
    main()
