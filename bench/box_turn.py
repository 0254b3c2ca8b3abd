"""Where a command-box policy's turn is lost: the feet's yaw split into swing and stance, the yaw joints' swing.

A walking robot turns by its feet: over a steady walk the base's mean yaw rate equals each foot's, and a foot's yaw
changes in two phases, which call for different fixes:

- **swing**: the foot is placed turned (its yaw changes while it is off the floor): the policy's choice; a swing
  share below the command means the policy places its feet with less turn than asked for;
- **stance twist**: the foot turns while on the floor (about its contact, or sliding): a stance share against the
  turn means the floor takes back part of what the placement gave.

For each command (default: turning on the spot and while walking at 0.3 m/s, both ways, and straight) the run's
policy (newest checkpoint, deterministic, nominal physics, training's solver) holds it for ``--seconds`` with
``--robots`` robots from the reference state; after ``--settle`` s it prints the base's mean yaw rate, each foot's
mean yaw rate split into its swing and stance shares (rad/s of the whole window), and the range of the yaw joints
(the legs' joints with "yaw" in the name) over the window against the range of the library's cycle for the
command (what the reference asks of them) and the range of their targets (what the policy asks of them: above the
joints' own range, the servos lag it), and what the box's fine yaw term reads of it: the base yaw rate's sway (its
standard deviation over the window, per robot), the term's kernel RBF(wz, wz*, 0.1) averaged over the window (what
training collects) and at the window's mean yaw rate (what it would pay for the mean turn without the sway): where
the sway is as wide as the kernel, the kernel pays for a quiet yaw more than for the commanded mean.
``--with-noise`` samples the policy with its training noise instead (mean + std * N(0, 1), as PPO collects: what
training rewards, against what is deployed; ``bench/noise_gap.py``).
``--json`` writes it. A short simulation: a few seconds.

    python bench/box_turn.py runs/box --json box_turn.json
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from policy_args import box_run_library, held_commands

DEFAULT_COMMANDS = "0,0,0.8;0,0,-0.8;0.3,0,0.8;0.3,0,-0.8;0.3,0,0"


def _fine_yaw_reading(wz: np.ndarray, wz_command: float) -> dict[str, float]:
    """The base yaw rate's sway and the fine yaw kernel over a window, ``wz`` (T, robots) [rad/s]: the mean over
    the robots of each one's std, of RBF(wz, wz*, ANG_VEL_FINE_SIGMA2) over the window, and of the RBF at its mean."""
    from rl.rewards.terms import ANG_VEL_FINE_SIGMA2

    def kernel(x: np.ndarray) -> float:
        return float(np.exp(-((x - wz_command) ** 2) / ANG_VEL_FINE_SIGMA2).mean())

    return {"wz_sway": float(wz.std(axis=0).mean()), "fine_wz_kernel": kernel(wz),
            "fine_wz_kernel_at_mean": kernel(wz.mean(axis=0))}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run", type=Path, help="a command-box run folder (gaitref train LIB --commands ...)")
    ap.add_argument("--commands", default=DEFAULT_COMMANDS, help="'vx,vy,wz;...' [m/s, m/s, rad/s]")
    ap.add_argument("--robots", type=int, default=4, help="robots per command")
    ap.add_argument("--seconds", type=float, default=6.0)
    ap.add_argument("--settle", type=float, default=2.0, help="seconds left out at the start")
    ap.add_argument("--with-noise", action="store_true",
                    help="sample the policy with its exploration noise (as training does), not its mean")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    commands = held_commands(args.commands)
    lib, robot = box_run_library(args.run)

    import torch

    from rl.evaluation.box import HeldCommands
    from rl.evaluation.policy import evaluation_env, sampled

    p, r = len(commands), args.robots
    env, policy, _ = evaluation_env(robot, lib, args.run, p * r, args.seconds)
    if args.with_noise:
        torch.manual_seed(0)
        policy = sampled(policy)
    names = [robot.joint_names[j] for j in env.imitated]
    yaw_cols = [c for c, n in enumerate(names) if "yaw" in n and ("left" in n or "right" in n)]
    settle = int(round(args.settle / env.dt))
    yaw_joints = [env.imitated[c] for c in yaw_cols]  # the same joints among all of the robot's
    wz, contact, foot_yaw, q, q_ref, q_target = [], [], [], [], [], []
    run = HeldCommands(env, policy, commands, seconds=args.seconds)
    for k in run:
        if k >= settle:  # the targets this step's action set
            q_target.append(env.last_targets[:, yaw_joints].copy())
        if k >= settle - 1:
            s = env.last_quantities
            wz.append(s.w_base[:, 2].copy())
            contact.append(s.contact.copy())
            foot_yaw.append(s.foot_yaw.copy())
            q.append(s.q[:, yaw_cols].copy())
            q_ref.append(s.q_ref[:, yaw_cols].copy())
    alive, dt = run.alive, env.dt
    wz, contact = np.array(wz)[1:], np.array(contact)  # (T, N), (T + 1, N, 2)
    dyaw = np.diff(np.unwrap(np.array(foot_yaw), axis=0), axis=0)  # (T, N, 2): yaw change over each step
    on = contact[1:] & contact[:-1]  # on the floor at both ends of the step
    q, q_ref, q_target = np.array(q), np.array(q_ref), np.array(q_target)  # (T + 1, N, J), (T, N, J)
    window = dyaw.shape[0] * dt
    rows = []
    how = "with its training noise" if args.with_noise else "mean action"
    print(f"{args.run}: {how}, {r} robots per command, {args.seconds:g} s, scored after {args.settle:g} s; foot yaw "
          f"rates [rad/s] averaged over both feet and the window; yaw joints: {', '.join(names[c] for c in yaw_cols)}")
    print(f"{'command (vx, vy, wz)':>24} {'falls':>5} {'base wz':>8} {'foot wz':>8} {'swing':>7} {'stance':>7} "
          f"{'yaw-joint range (ref)':>22} {'target':>7} {'sway':>6} {'E[fine]':>7} {'fine(mean)':>10}")
    for g in range(p):
        ids = np.arange(g * r, (g + 1) * r)
        up = ids[alive[ids]]
        row = {"command": commands[g].tolist(), "falls": int(r - len(up)),
               # what the library's cycle asks of the yaw joints at the command (whatever the policy does)
               "yaw_joint_range_ref": float(np.ptp(q_ref[:, ids], axis=0).mean())}
        if len(up):
            d = dyaw[:, up]
            row.update(
                base_wz=float(wz[:, up].mean()),
                foot_wz=float(d.sum(axis=0).mean() / window),
                swing_wz=float(np.where(on[:, up], 0.0, d).sum(axis=0).mean() / window),
                stance_wz=float(np.where(on[:, up], d, 0.0).sum(axis=0).mean() / window),
                yaw_joint_range=float(np.ptp(q[:, up], axis=0).mean()),
                # what the policy asked of them: a target range above the joints' own means the servos lag it
                yaw_target_range=float(np.ptp(q_target[:, up], axis=0).mean()),
                **_fine_yaw_reading(wz[:, up], commands[g][2]))
            c = commands[g]
            print(f"  ({c[0]:+.2f}, {c[1]:+.2f}, {c[2]:+.2f}) {row['falls']:5d} {row['base_wz']:+8.3f} "
                  f"{row['foot_wz']:+8.3f} {row['swing_wz']:+7.3f} {row['stance_wz']:+7.3f} "
                  f"{row['yaw_joint_range']:10.3f} ({row['yaw_joint_range_ref']:.3f}) rad "
                  f"{row['yaw_target_range']:7.3f} {row['wz_sway']:6.3f} {row['fine_wz_kernel']:7.3f} "
                  f"{row['fine_wz_kernel_at_mean']:10.3f}")
        rows.append(row)
    if args.json is not None:
        from gaitref.atomic import write_json_atomic

        write_json_atomic(args.json, {"run": str(args.run), "robots": r, "seconds": args.seconds,
                                      "settle_s": args.settle, "with_noise": args.with_noise,
                                      "yaw_joints": [names[c] for c in yaw_cols],
                                      "commands": rows})


if __name__ == "__main__":
    main()
