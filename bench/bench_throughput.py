"""Throughput benchmark (issue 4): environment collection vs bare physics vs a Python loop, and end to end.

All on the MOS scene with the training settings (5 ms physics step, 4 substeps per 50 Hz policy
step, the env's solver iterations), from reference state initialisation of the vx = 0.4 m/s
reference, random actions:
- collection: MimicEnv.step (physics + observations + rewards + resets), policy excluded;
- bare physics: mujoco.batch.Batch.step(nstep=4) on the same model and number of simulations;
- Python loop: one MjData per simulation, mujoco.mj_step(nstep=4) in a Python for loop;
- end to end: PPO training samples/s (collection with the policy + update), fp32 and bf16 updates.
Targets: collection >= 85 % of bare physics and >= 2x the Python loop; end to end >= 15k samples/s.

    python bench/bench_throughput.py [--envs 2048] [--iterations 6]
"""

from __future__ import annotations

import argparse
import csv
import statistics
import tempfile
import time
from pathlib import Path

import mujoco
import numpy as np
import torch


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--envs", type=int, default=2048)
    ap.add_argument("--iterations", type=int, default=6)
    args = ap.parse_args()

    from gaitref import reference
    from gaitref.gait import GaitParams
    from gaitref.robot import load_robot
    from rl.config import EnvConfig, PPOConfig, TrainConfig
    from rl.env import MimicEnv
    from rl.train import train

    r = load_robot("mos")
    ref = reference.make_reference(r, GaitParams.for_robot(r.spec.gait_defaults, vx=0.4, cycles=4))
    n = args.envs
    env = MimicEnv(r, ref, EnvConfig(num_envs=n), seed=0)
    rng = np.random.default_rng(0)
    acts = [torch.from_numpy(rng.normal(scale=0.5, size=(n, r.nj)).astype(np.float32)) for _ in range(8)]
    K = 40
    for a in acts[:3]:
        env.step(a)
    t0 = time.perf_counter()
    for k in range(K):
        env.step(acts[k % len(acts)])
    collect = n * K / (time.perf_counter() - t0)

    t0 = time.perf_counter()
    for _ in range(K):
        env.batch.step(nstep=env.physics.substeps)
    bare = n * K / (time.perf_counter() - t0)

    m = env.model
    n_loop = min(n, 256)
    datas = []
    for i in range(n_loop):
        d = mujoco.MjData(m)
        d.qpos[:] = env._qpos[i]
        d.qvel[:] = env._qvel[i]
        d.ctrl[:] = env._ctrl[i]
        datas.append(d)
    t0 = time.perf_counter()
    for _ in range(K // 2):
        for d in datas:
            mujoco.mj_step(m, d, nstep=env.physics.substeps)
    loop = n_loop * (K // 2) / (time.perf_counter() - t0)
    del env

    e2e = {}
    for bf16 in (False, True):
        cfg = TrainConfig(env=EnvConfig(num_envs=n), ppo=PPOConfig(mixed_precision=bf16),
                          iterations=args.iterations, save_interval=1000)
        with tempfile.TemporaryDirectory() as tmp:
            train(r, ref, cfg, Path(tmp) / "run")
            rows = list(csv.DictReader((Path(tmp) / "run" / "progress.csv").open()))[1:]
        keys = ("samples_per_s", "collect_s", "learn_s")
        e2e[bf16] = tuple(statistics.median(float(x[k]) for x in rows) for k in keys)
    print(f"MOS, {n} simulations, 4 substeps of 5 ms per policy step, {torch.get_num_threads()} torch threads")
    print(f"collection (env.step, no policy): {collect:9.0f} policy-steps/s")
    print(f"bare mujoco.batch physics:        {bare:9.0f} policy-steps/s   collection/bare = {collect / bare:.2f}")
    print(f"Python loop over MjData ({n_loop}):   {loop:9.0f} policy-steps/s   collection/loop = {collect / loop:.2f}")
    for bf16, (sps, c, lrn) in e2e.items():
        print(f"end to end PPO ({'bf16' if bf16 else 'fp32'} update):   {sps:9.0f} samples/s "
              f"(collect {c:.2f} s + learn {lrn:.2f} s per {n * 24} samples)")
    print("targets: collection/bare >= 0.85, collection/loop >= 2, end to end >= 15000 samples/s")


if __name__ == "__main__":
    main()
