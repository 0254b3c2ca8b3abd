"""A trained policy with and without its exploration noise: the gap between what training rewards and what is deployed.

PPO collects its samples with the Gaussian policy (mean + std * N(0, 1) on every action); the periodic
evaluations, `gaitref eval`, `play` and the exported controller run the mean alone. Where the two walk
differently, training optimises a gait the deployed policy does not have. This runs a run's policy (its newest
checkpoint, or ``--checkpoint``) both ways, in the evaluation's robots, start states and nominal physics, and
prints the walking report of each side by side (the second with the checkpoint's std, sampled from
``--noise-seed``).

    python bench/noise_gap.py runs/s20/g1_..._seed1 --robot docs/results/2026-12-20-g1/g1_bent.toml \\
        --ref runs/s20/g1_bent_ref_vx+0.40.npz --json gap.json

Run alone: it is a short simulation (two 20 s evaluations of 16 robots; about 20 s for the G1).
"""

from __future__ import annotations

import json

from policy_args import load_policy_env, policy_parser

#: The figures printed, from the WalkReport: (label, attribute or achieved index, format).
ROWS = (("vx [m/s]", 0, "{:+.3f}"), ("vy [m/s]", 1, "{:+.3f}"), ("wz [rad/s]", 2, "{:+.3f}"),
        ("falls", "falls", "{}"), ("steps/s", "step_frequency_hz", "{:.2f}"),
        ("double support", "double_support_fraction", "{:.2f}"), ("hops/s", "hop_rate_hz", "{:.2f}"),
        ("sliding [cm/s]", "stance_slip_mps", "{:.1f}"), ("mean |torque| [Nm]", "mean_abs_torque_nm", "{:.1f}"),
        ("time at the envelope", "envelope_fraction", "{:.2f}"), ("walks", "walks", "{}"))


def _value(rep, key):
    if isinstance(key, int):
        return rep.achieved[key]
    v = getattr(rep, key)
    return 100.0 * v if key == "stance_slip_mps" else v


def main() -> None:
    ap = policy_parser(__doc__)
    ap.add_argument("--noise-seed", type=int, default=0)
    args = ap.parse_args()

    import torch

    from rl.evaluation.policy import sampled
    from rl.evaluation.rollout import evaluate_walking
    from rl.training.noise import noise_std

    _, env, actor, cfg = load_policy_env(args)
    mean = evaluate_walking(env, actor, args.seconds, seed=cfg.seed)
    torch.manual_seed(args.noise_seed)
    noisy = evaluate_walking(env, sampled(actor), args.seconds, seed=cfg.seed)
    std = noise_std(actor)
    print(f"{args.run.name}: {args.robots} robots x {args.seconds:g} s, nominal physics; action std {std:.3f}")
    print(f"  {'':22s} {'mean action':>12s} {'with noise':>12s}")
    for label, key, fmt in ROWS:
        print(f"  {label:22s} {fmt.format(_value(mean, key)):>12s} {fmt.format(_value(noisy, key)):>12s}")
    if args.json:
        args.json.write_text(json.dumps({"run": args.run.name, "checkpoint": str(args.checkpoint or "newest"),
                                         "robots": args.robots, "seconds": args.seconds, "action_std": std,
                                         "mean_action": mean.to_dict(), "with_noise": noisy.to_dict()}, indent=1))


if __name__ == "__main__":
    main()
