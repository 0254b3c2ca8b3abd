"""A policy's rhythm and stride against its reference's, and what its clock does over the gait cycle.

A policy that walks faster than its reference takes longer steps, quicker steps, or both. This runs a run's
policy (its newest checkpoint, or ``--checkpoint``) deterministically in the evaluation's robots, start states
and nominal physics, and prints: its speed, step frequency and step length (vx / steps per second) beside the
reference's, the time at the servos' torque-speed envelope, and, under the learned clock (``--clock learned``),
the mean phase rate and the rate in each eighth of the gait cycle (a clock that slows in one part of the
cycle and hurries in another warps the reference in time, without changing its mean rhythm).

    python bench/clock_gait.py runs/clock/t22_clock_s1/task2.2_... --ref runs/clock/t22_clock_s1/ref_vx+0.15.npz

Run alone: a short simulation (one 20 s evaluation of 16 robots, about 10 s for MOS).
"""

from __future__ import annotations

import json

import numpy as np
from policy_args import load_policy_env, policy_parser

#: Parts of the gait cycle the clock's rate is averaged over.
BINS = 8


def main() -> None:
    args = policy_parser(__doc__).parse_args()

    from rl.evaluation.rollout import evaluate_walking

    ref, env, actor, cfg = load_policy_env(args)
    rates, phases = [], []

    def record(e, k: int) -> None:
        up = e._qpos[:, 2] >= e.robot.spec.fall_height
        rates.append(np.where(up, e.clock_rate, np.nan))
        phases.append(e.phase())

    rep = evaluate_walking(env, actor, args.seconds, seed=cfg.seed, frame_callback=record)
    rate, phase = np.array(rates), np.array(phases, dtype=float)
    # the rate of step k moved the phase from phase[k-1] to phase[k]: bin it by where that step started
    start = (phase[:-1] / env.fpc * BINS).astype(int) % BINS
    by_bin = [float(np.nanmean(rate[1:][start == b])) if np.any(start == b) else float("nan") for b in range(BINS)]
    ref_hz = 1.0 / ref.gait.step_period
    ref_step = ref.gait.vx / ref_hz
    vx, hz = rep.achieved[0], rep.step_frequency_hz
    out = {
        "run": args.run.name, "clock": cfg.env.clock, "robots": args.robots, "seconds": args.seconds,
        "vx_mps": vx, "target_vx_mps": cfg.env.target[0], "reference_vx_mps": ref.gait.vx,
        "step_frequency_hz": hz, "reference_step_frequency_hz": ref_hz,
        "step_length_m": vx / hz if hz > 0 else float("nan"), "reference_step_length_m": ref_step,
        "envelope_fraction": rep.envelope_fraction, "falls": rep.falls, "walks": rep.walks,
        "clock_rate_mean": float(np.nanmean(rate)), "clock_rate_by_cycle_eighth": by_bin,
        "failed_checks": rep.failed_checks,
    }
    print(f"{args.run.name}: {args.robots} robots x {args.seconds:g} s, nominal physics, clock {cfg.env.clock}")
    print(f"  {'':24s} {'policy':>9s} {'reference':>10s}")
    print(f"  {'vx [m/s]':24s} {vx:+9.3f} {ref.gait.vx:+10.3f}   (target {cfg.env.target[0]:+.2f})")
    print(f"  {'steps per second':24s} {hz:9.2f} {ref_hz:10.2f}")
    print(f"  {'step length [m]':24s} {out['step_length_m']:9.3f} {ref_step:10.3f}")
    print(f"  time at the envelope {rep.envelope_fraction:.2f}; falls {rep.falls}; walks {rep.walks}")
    print(f"  clock rate: mean {out['clock_rate_mean']:.3f}; by eighth of the cycle "
          + " ".join(f"{r:.2f}" for r in by_bin))
    if rep.failed_checks:
        print("  fails: " + "; ".join(rep.failed_checks))
    if args.json:
        args.json.write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
