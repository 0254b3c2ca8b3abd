"""What the physics step costs, and which cheaper settings keep the physics (issue 8, throughput).

On walking states (the policy of a run that walks, with exploration noise 0.1 as in training), each
variant of the training scene's MuJoCo options is measured twice:
- speed: ``MimicEnv.step`` with 1024 simulations (policy excluded), policy steps per second;
- fidelity: the same policy evaluated deterministically (32 robots, 20 s, the walking criterion)
  on the variant: a setting that changes the physics changes the gait a trained policy produces.

    python bench/bench_physics.py --run RUN --ref REF.npz

RUN is a run folder whose policy walks (e.g. task 1.2 of ``bench/bench_learning.py``), REF its
reference. Variants: the run's scene (its solver and iterations, no constraint islands), constraint
islands on (MuJoCo's default), fewer Newton iterations, the CG and PGS solvers, 10 iterations (the
check's), physics steps of 2.5, 6.67 and 10 ms (the control period stays 20 ms), and, for scale, the
cost of joint friction and of the touch sensors (those two change the model, so they are not
candidates). ``--only step PGS`` measures the variants whose names contain one of the words (the run's
scene always). Run it alone: 2 cores are the budget.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import mujoco
import torch

Mod = Callable[[mujoco.MjModel], None]


def _set(**opt) -> Mod:
    def mod(m: mujoco.MjModel) -> None:
        for k, v in opt.items():
            setattr(m.opt, k, v)
    return mod


def _flag(bit: int, on: bool) -> Mod:
    def mod(m: mujoco.MjModel) -> None:
        m.opt.disableflags = (m.opt.disableflags | bit) if on else (m.opt.disableflags & ~bit)
    return mod


D = mujoco.mjtDisableBit
#: Variants that change the physics step itself: PhysicsConfig fields (the control period stays 20 ms).
STEP_VARIANTS: dict[str, dict] = {
    "PGS, 2.5 ms step (8 substeps)": {"solver": "pgs", "timestep": 0.0025},
    "Newton, 2.5 ms step (8 substeps)": {"solver": "newton", "timestep": 0.0025},
    "PGS, 6.67 ms step (3 substeps)": {"solver": "pgs", "timestep": 0.02 / 3},
    "PGS, 10 ms step (2 substeps)": {"solver": "pgs", "timestep": 0.01},
    "Newton, 10 ms step (2 substeps)": {"solver": "newton", "timestep": 0.01},
}
VARIANTS: dict[str, Mod] = {
    "the run's scene (its solver, 5 ms step, no islands)": lambda m: None,
    "constraint islands on": _flag(int(D.mjDSBL_ISLAND), False),
    "Newton, 10 iterations (the check's)": _set(solver=mujoco.mjtSolver.mjSOL_NEWTON, iterations=10, ls_iterations=10),
    "Newton, 2 iterations": _set(solver=mujoco.mjtSolver.mjSOL_NEWTON, iterations=2),
    "Newton, 1 iteration": _set(solver=mujoco.mjtSolver.mjSOL_NEWTON, iterations=1),
    "CG, 4 iterations": _set(solver=mujoco.mjtSolver.mjSOL_CG),
    "PGS, 4 iterations": _set(solver=mujoco.mjtSolver.mjSOL_PGS),
    "PGS, 3 iterations": _set(solver=mujoco.mjtSolver.mjSOL_PGS, iterations=3),
    "PGS, 6 iterations": _set(solver=mujoco.mjtSolver.mjSOL_PGS, iterations=6),
    "PGS, 10 iterations": _set(solver=mujoco.mjtSolver.mjSOL_PGS, iterations=10, ls_iterations=10),
    "no joint friction (model change)": _flag(int(D.mjDSBL_FRICTIONLOSS), True),
    "no sensors (model change)": _flag(int(D.mjDSBL_SENSOR), True),
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--run", required=True, type=Path, help="run folder of a policy that walks")
    ap.add_argument("--ref", required=True, type=Path, help="its reference (.npz)")
    ap.add_argument("--envs", type=int, default=1024)
    ap.add_argument("--steps", type=int, default=30, help="policy steps timed per variant and round")
    ap.add_argument("--rounds", type=int, default=4, help="interleaved timing rounds (the median is reported)")
    ap.add_argument("--only", nargs="*", default=[], help="variants whose name contains one of these (the run's "
                    "own scene is always measured)")
    args = ap.parse_args()

    import rl.env.mimic as env_module
    from gaitref.authoring import reference
    from gaitref.robot import load_robot
    from rl.config import RandomizationConfig, TrainConfig
    from rl.evaluation.policy import load_policy
    from rl.evaluation.rollout import evaluate_walking
    from rl.runs.folder import load_run_config, run_physics

    robot = load_robot("mos")
    ref = reference.load(args.ref, robot)
    saved = load_run_config(args.run)
    cfg = TrainConfig.from_dict(saved["train"])
    physics = run_physics(saved)
    build = env_module.build_model

    def env_with(name: str, n: int, **env_changes):
        mod = VARIANTS.get(name, lambda m: None)
        step = STEP_VARIANTS.get(name, {})
        if "solver" in step:
            env_changes["solver"] = step["solver"]
        phys = replace(physics, timestep=step.get("timestep", physics.timestep))

        def patched(*a, **k):  # the variant's options on the scene the environment compiles
            m = build(*a, **k)
            mod(m)
            return m
        env_module.build_model = patched
        try:
            e = env_module.MimicEnv(robot, ref, replace(cfg.env, num_envs=n, **env_changes), seed=cfg.seed,
                                    physics=phys)
        finally:
            env_module.build_model = build
        return e, load_policy(args.run, e, cfg)

    print(f"MOS, {args.run.name}: {args.envs} simulations for speed (median of {args.rounds} interleaved rounds of "
          f"{args.steps} policy steps), 32 robots x 20 s for fidelity, {torch.get_num_threads()} torch threads")
    base = next(iter(VARIANTS))  # the run's own scene, always measured: the speeds are relative to it
    names = [base, *[n for n in [*VARIANTS, *STEP_VARIANTS][1:] if not args.only or any(o in n for o in args.only)]]
    envs = {name: env_with(name, args.envs) for name in names}
    obs = {name: e.get_observations() for name, (e, _) in envs.items()}
    times: dict[str, list[float]] = {name: [] for name in names}
    with torch.inference_mode():
        for r in range(args.rounds + 1):  # round 0 warms up (and leaves the reset transients)
            for name, (env, policy) in envs.items():
                spent = 0.0
                for _ in range(args.steps):
                    a = policy(obs[name])
                    a = a + 0.1 * torch.randn_like(a)
                    t0 = time.perf_counter()
                    obs[name], *_ = env.step(a)
                    spent += time.perf_counter() - t0
                if r:
                    times[name].append(args.envs * args.steps / spent)
    del envs, obs
    print(f"{'variant':44s} {'steps/s':>8s} {'vs shipped':>10s}   walks  falls  steps/s  peak joint speed"
          "     vx      wz  clearance  at envelope")
    base_rate = statistics.median(times[base])
    for name in names:
        rate = statistics.median(times[name])
        env, policy = env_with(name, 32, episode_s=21.0, random_initial_episode_length=False,
                               randomization=RandomizationConfig())
        rep = evaluate_walking(env, policy, 20.0, seed=cfg.seed)
        print(f"{name:44s} {rate:8.0f} {(rate / base_rate - 1) * 100:+9.0f} %   {'yes' if rep.walks else 'no':5s} "
              f"{rep.falls:3d}/{rep.envs}  {rep.step_frequency_hz:6.2f}  {rep.peak_joint_speed_ratio * 100:5.0f} %"
              "          "
              f"{rep.achieved[0]:+.3f} {rep.achieved[2]:+.3f}  {rep.swing_clearance_m * 1000:4.1f} mm  "
              f"{rep.envelope_fraction * 100:5.1f} %",
              flush=True)


if __name__ == "__main__":
    main()
