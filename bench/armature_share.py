"""How much of a walking policy's servo torque goes into spinning the servos' rotors (the armature), and how fast
the same policy walks on servos with less of it: issue 26's "the armature's share" of the speed deficit.

A servo's gearbox reflects its rotor's inertia onto the joint (the armature, BAM's identified 0.012 kg m^2 for
the MX-64 and 0.027 for the MX-106). Every joint acceleration
then costs ``armature * qacc`` of the servo's torque on top of what the links need. This runs a run's policy
(its newest checkpoint) deterministically in the evaluation's robots, start states and nominal physics, and
prints, per scale of the robot's armature (``--scales``, 1 first: the identified servos):

- the policy's vx, steps per second, step length, falls and time at the torque-speed envelope;
- the rotor's share of the torque: mean |armature * qacc| over mean |servo torque|, over all leg joints and on
  the steps a servo is at its envelope; the time a leg servo is at the envelope (``leg_envelope_fraction``) and
  the same once the rotor's torque is taken off (|torque - armature * qacc| < the limit): a first-order estimate
  of how much of the envelope the armature makes, on the policy's own motion.

The replays at lower scales keep the policy as trained (on scale 1, randomised x0.8-1.2): they bound what the
same gait gains; a policy trained on lighter rotors could gain more.

    python bench/armature_share.py runs/rev/tw1/task2.3_... --ref runs/rev/tw1/ref_vx-0.40.npz --json share.json

Run alone: one 20 s evaluation of 16 robots per scale (about 10 s each for MOS).
"""

from __future__ import annotations

import json

import numpy as np
from policy_args import policy_parser


def _replay(args, scale: float) -> dict:
    from gaitref.authoring import reference
    from gaitref.criterion import SATURATION
    from gaitref.robot import load_robot
    from rl.evaluation.policy import evaluation_env
    from rl.evaluation.rollout import evaluate_walking

    robot = load_robot(args.robot)
    robot.armature = robot.armature * scale
    ref = reference.load(args.ref, robot)
    env, actor, cfg = evaluation_env(robot, ref, args.run, args.robots, args.seconds, args.checkpoint)
    qacc = env.batch.bind("qacc")
    dof, act = env.index.dof, env.index.actuator
    legs = robot.leg_index.ravel()
    arm = robot.armature[legs]
    limit = env.model.actuator_forcerange[act, 1][legs]
    rotor, total, at_env, at_env_free = [], [], [], []

    def record(e, k: int) -> None:
        up = e._qpos[:, 2] >= e.robot.spec.fall_height
        tau = e._force[:, act][:, legs]
        t_rotor = arm * qacc[:, dof][:, legs]
        rotor.append(np.where(up[:, None], np.abs(t_rotor), np.nan))
        total.append(np.where(up[:, None], np.abs(tau), np.nan))
        on = np.any(np.abs(tau) >= SATURATION * limit, axis=1)
        off_free = np.any(np.abs(tau - t_rotor) >= SATURATION * limit, axis=1)
        at_env.append(np.where(up, on, np.nan))
        at_env_free.append(np.where(up, off_free, np.nan))

    rep = evaluate_walking(env, actor, args.seconds, seed=cfg.seed, frame_callback=record)
    rotor_a, total_a = np.array(rotor), np.array(total)
    on_a = np.array(at_env)
    on_mask = on_a == 1.0
    hz = rep.step_frequency_hz
    return {
        "armature_scale": scale, "vx_mps": rep.achieved[0], "step_frequency_hz": hz,
        "step_length_m": rep.achieved[0] / hz if hz > 0 else float("nan"), "falls": rep.falls,
        "envelope_fraction": rep.envelope_fraction, "walks": rep.walks, "failed_checks": rep.failed_checks,
        "rotor_torque_share": float(np.nanmean(rotor_a) / np.nanmean(total_a)),
        "rotor_torque_share_at_envelope": (float(np.nanmean(rotor_a[on_mask]) / np.nanmean(total_a[on_mask]))
                                           if on_mask.any() else float("nan")),
        "leg_envelope_fraction": float(np.nanmean(on_a)),
        "envelope_fraction_without_rotor_torque": float(np.nanmean(np.array(at_env_free))),
        "leg_armature_kgm2": [float(a) for a in arm],
    }


def main() -> None:
    ap = policy_parser(__doc__)
    ap.add_argument("--scales", default="1,0.5,0.25", help="armature factors, comma-separated (1 first)")
    args = ap.parse_args()
    scales = [float(s) for s in args.scales.split(",")]
    rows = [_replay(args, s) for s in scales]
    print(f"{args.run.name}: {args.robots} robots x {args.seconds:g} s, nominal physics, leg joints")
    print(f"  {'armature x':>10s} {'vx':>7s} {'steps/s':>8s} {'step m':>7s} {'falls':>5s} {'envelope':>9s} "
          f"{'rotor share':>11s} {'at env.':>8s} {'env. w/o rotor':>14s}")
    for r in rows:
        print(f"  {r['armature_scale']:10.2f} {r['vx_mps']:+7.3f} {r['step_frequency_hz']:8.2f} "
              f"{r['step_length_m']:7.3f} {r['falls']:5d} {r['envelope_fraction']:9.2f} "
              f"{r['rotor_torque_share']:11.2f} {r['rotor_torque_share_at_envelope']:8.2f} "
              f"{r['envelope_fraction_without_rotor_torque']:14.2f}")
    if args.json:
        args.json.write_text(json.dumps({"run": args.run.name, "robots": args.robots, "seconds": args.seconds,
                                         "rows": rows}, indent=1))


if __name__ == "__main__":
    main()
