"""Learning benchmark (issue 4): paper tasks on MOS with a wall-clock budget.

Trains from a reference toward a target with a weighting strategy and reports the Performance
curve (episode sum of r^P over the 20 s maximum episode, in [0, 1]) and the wall time at which
it first exceeds 0.5 (the paper: "Performance larger than 0.5 means the robot is going to
achieve the target").

    python bench/bench_learning.py --ref out/ref_vx0.4.npz --target 0.4,0,0 --minutes 30 --out runs/task1.1
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ref", required=True)
    ap.add_argument("--target", default="0.4,0,0")
    ap.add_argument("--weights", default="ada")
    ap.add_argument("--envs", type=int, default=2048)
    ap.add_argument("--steps", type=int, default=24)
    ap.add_argument("--minutes", type=float, default=30.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--bf16", action="store_true")
    ap.add_argument("--entropy", type=float, default=None, help="PPO entropy coefficient (default: legged_gym's 0.01)")
    ap.add_argument("--out", required=True)
    args = ap.parse_args()

    from gaitref import reference
    from gaitref.robot import load_robot
    from rl.config import EnvConfig, PPOConfig, TrainConfig
    from rl.train import train

    ref = reference.load(args.ref)
    robot = load_robot(ref.meta["robot"]["name"])
    target = tuple(float(x) for x in args.target.split(","))
    cfg = TrainConfig(env=EnvConfig(num_envs=args.envs, target=target, weighting=args.weights),
                      ppo=PPOConfig(num_steps_per_env=args.steps, mixed_precision=args.bf16,
                                    **({} if args.entropy is None else {"entropy_coef": args.entropy})),
                      iterations=100000, save_interval=50, seed=args.seed)
    budget = args.minutes * 60
    t0 = time.perf_counter()
    crossed: list[float] = []

    def on_iteration(row: dict[str, float], done: int, total: int) -> bool:
        wall = time.perf_counter() - t0
        if row["performance"] > 0.5 and not crossed:
            crossed.append(wall)
        if done % 10 == 0:
            print(f"it {row['iteration']:5d}  wall {wall:7.1f} s  samples/s {row['samples_per_s']:7.0f}  "
                  f"Performance {row['performance']:.3f}  Imitation {row['imitation']:.3f}  "
                  f"w^P {row['omega_mean']:.2f}  ep {row['episode_length_s']:.1f} s  vx {row['vx']:+.2f}", flush=True)
        return wall > budget

    run = train(robot, ref, cfg, Path(args.out), reference_path=Path(args.ref), on_iteration=on_iteration)
    import csv

    rows = list(csv.DictReader((run / "progress.csv").open()))
    best = max(rows, key=lambda r: float(r["performance"]))
    print(f"task: ref vx={ref.meta['gait']['vx']} -> target {target}, weighting {args.weights}, "
          f"{args.envs} envs x {args.steps} steps")
    print(f"iterations {len(rows)}, wall {float(rows[-1]['wall_s']):.0f} s, "
          f"mean samples/s {sum(float(r['samples_per_s']) for r in rows) / len(rows):.0f}")
    print(f"best Performance {float(best['performance']):.3f} at iteration {best['iteration']} "
          f"({float(best['wall_s']):.0f} s)")
    print(f"Performance > 0.5 first at {crossed[0]:.0f} s" if crossed else "Performance never exceeded 0.5")


if __name__ == "__main__":
    main()
