"""How much a trained policy withstands: pushes, friction, latency, observation noise.

Each test runs the run's deterministic policy in a few robots from random phases of the reference
(as the walking evaluation does), under one fixed perturbation set through
:class:`rl.env.randomization.RandomizationConfig` with a single value per range, and reports the
largest (or the range of) perturbation it survives or walks under. ``bench/bench_robustness.py``
prints the table of ``docs/robustness.md`` from these functions.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from gaitref.authoring import reference
from rl.config import TrainConfig
from rl.env.mimic import MimicEnv
from rl.env.randomization import RandomizationConfig
from rl.evaluation.rollout import WalkReport, evaluate_walking

#: Push directions in the base frame: "front" pushes backwards (the push comes from ahead), "side" to the left.
PUSH_DIRECTIONS = {"front": (-1.0, 0.0), "back": (1.0, 0.0), "side": (0.0, 1.0)}


@dataclass
class PolicyUnderTest:
    """A run's policy and what it needs to be evaluated under other conditions."""

    run: Path
    cfg: TrainConfig
    saved: dict[str, Any]
    robot: Any
    ref: Any
    policy: Callable[[Any], Any]

    @classmethod
    def load(cls, run: str | Path, ref_path: str | Path | None = None) -> PolicyUnderTest:
        """The run's newest policy, on the reference at ``ref_path`` (default: the one the run records)."""
        from gaitref.deploy.policy_file import trained_robot_spec
        from rl.evaluation.policy import load_policy
        from rl.runs.folder import load_run_config, run_physics

        run = Path(run)
        saved = load_run_config(run)
        cfg = TrainConfig.from_dict(saved["train"])
        ref, robot = reference.load_with_robot(ref_path or saved["reference_path"], trained_robot_spec(saved))
        probe = MimicEnv(robot, ref, replace(cfg.env, num_envs=1, randomization=RandomizationConfig()),
                         physics=run_physics(saved))
        return cls(run=run, cfg=cfg, saved=saved, robot=robot, ref=ref, policy=load_policy(run, probe, cfg))

    def env(self, rnd: RandomizationConfig, envs: int, seconds: float) -> MimicEnv:
        from rl.runs.folder import run_physics

        c = replace(self.cfg.env, num_envs=envs, episode_s=seconds + 1.0, random_initial_episode_length=False,
                    clock_random_start=False, randomization=rnd)
        return MimicEnv(self.robot, self.ref, c, seed=self.cfg.seed, physics=run_physics(self.saved))

    def evaluate(self, rnd: RandomizationConfig, *, envs: int = 16, seconds: float = 6.0, seed: int = 0,
                 frame_callback: Callable[[MimicEnv, int], None] | None = None) -> WalkReport:
        return evaluate_walking(self.env(rnd, envs, seconds), self.policy, seconds, seed=seed,
                                frame_callback=frame_callback)


def total_mass_kg(env: MimicEnv) -> float:
    return float(env.model.body_mass.sum())


def push_once(env: MimicEnv, impulse_ns: float, direction: str, at_s: float) -> Callable[[MimicEnv, int], None]:
    """A ``frame_callback`` that pushes every robot of ``env`` once, ``at_s`` into the rollout, with
    ``impulse_ns`` [N s] in ``direction`` (:data:`PUSH_DIRECTIONS`, the robot's heading frame, at the base)."""
    ux, uy = PUSH_DIRECTIONS[direction]
    dv = impulse_ns / total_mass_kg(env)
    k_push = int(round(at_s / env.dt))

    def push(e: MimicEnv, k: int) -> None:
        if k == k_push:
            w, z = e._qpos[:, 3], e._qpos[:, 6]
            yaw = 2 * np.arctan2(z, w)  # heading (roll and pitch are small while walking)
            c, s = np.cos(yaw), np.sin(yaw)
            e.push(np.arange(e.num_envs), dv * np.stack([c * ux - s * uy, s * ux + c * uy], axis=1))

    return push


def push_survived(p: PolicyUnderTest, impulse_ns: float, direction: str, *, envs: int = 16, at_s: float = 2.0,
                  after_s: float = 3.0, seed: int = 0) -> WalkReport:
    """Walk ``at_s``, push every robot once with ``impulse_ns`` [N s] in ``direction`` (base frame, at
    the base), walk ``after_s`` more; the report's ``falls`` say who did not survive."""
    env = p.env(RandomizationConfig(), envs, at_s + after_s)
    return evaluate_walking(env, p.policy, at_s + after_s, seed=seed,
                            frame_callback=push_once(env, impulse_ns, direction, at_s))


def largest_push(p: PolicyUnderTest, direction: str, impulses_ns: Sequence[float], **kw: Any) -> float:
    """The largest impulse of the ascending grid up to which every robot survives (0: not even the first)."""
    best = 0.0
    for j in impulses_ns:
        if push_survived(p, j, direction, **kw).falls:
            break
        best = j
    return best


def stays_up(r: WalkReport) -> bool:
    """No robot fell."""
    return r.falls == 0


def walks(r: WalkReport) -> bool:
    """Walks by the criterion of :mod:`gaitref.criterion`."""
    return r.walks


def contiguous_range(results: Sequence[tuple[float, WalkReport]], nominal: float,
                     ok: Callable[[WalkReport], bool]) -> tuple[float, float] | None:
    """The values around ``nominal`` (one of the values) over which ``ok`` holds without a gap (None: not at
    ``nominal`` itself)."""
    values = [v for v, _ in results]
    flags = [ok(r) for _, r in results]
    i = values.index(nominal)
    if not flags[i]:
        return None
    lo = hi = i
    while lo > 0 and flags[lo - 1]:
        lo -= 1
    while hi < len(values) - 1 and flags[hi + 1]:
        hi += 1
    return values[lo], values[hi]


def friction_sweep(p: PolicyUnderTest, frictions: Sequence[float], **kw: Any) -> list[tuple[float, WalkReport]]:
    """The walking report on each floor friction (training's floor: 1.0)."""
    return [(f, p.evaluate(RandomizationConfig(floor_friction=(f, f)), **kw)) for f in frictions]


def latency_sweep(p: PolicyUnderTest, latencies_s: Sequence[float], **kw: Any) -> list[tuple[float, WalkReport]]:
    """The walking report with each action latency [s] (training: 0 unless randomised)."""
    return [(lat, p.evaluate(RandomizationConfig(latency_s=(lat, lat)), **kw)) for lat in latencies_s]


def noise_sweep(p: PolicyUnderTest, noise: dict[str, float], multipliers: Sequence[float],
                **kw: Any) -> list[tuple[float, WalkReport]]:
    """The walking report with the observation noise amplitudes ``noise`` times each multiplier."""
    return [(m, p.evaluate(RandomizationConfig(obs_noise={k: v * m for k, v in noise.items()}), **kw))
            for m in multipliers]
