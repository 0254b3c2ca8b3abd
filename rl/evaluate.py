"""Deterministic evaluation of a trained policy on its target."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from gaitref.errors import GaitrefError
from gaitref.reference import Reference
from gaitref.robot import Robot
from gaitref.validate import number_problem
from rl.config import EnvConfig, TrainConfig
from rl.env import MimicEnv, quat_rotate_inverse

_CONTACT_Z = 0.005  # [m] a sole below this height counts as on the floor


@dataclass
class EvalReport:
    """Achieved motion vs the target, falls and gait statistics over one deterministic run."""

    seconds: float
    target: list[float]
    achieved: list[float]
    falls: int
    step_frequency_hz: float
    foot_clearance_m: float
    double_support_fraction: float
    mean_performance: float

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


#: Longest evaluation [s].
MAX_EVAL_S = 600.0


def load_policy(run: Path, env: MimicEnv, cfg: TrainConfig) -> Callable[[Any], torch.Tensor]:
    """The deterministic actor of ``run``'s newest usable checkpoint, loaded with ``weights_only=True``.

    The checkpoint (not the exported TorchScript ``policy.pt``) is read so that evaluation never
    runs code from a file and also works on an interrupted run.
    """
    from rl.train import make_runner, restore_latest

    runner = make_runner(env, cfg)
    restore_latest(Path(run), runner.alg)
    actor = runner.alg.get_policy()
    actor.eval()
    return actor


def evaluate(robot: Robot, ref: Reference, run: Path, seconds: float = 20.0, *,
             frame_callback: Any = None) -> EvalReport:
    """Run the exported policy deterministically for ``seconds``; a fall resets and is counted."""
    problem = number_problem("--seconds", seconds, 0.0, MAX_EVAL_S, lo_open=True, why="s")
    if problem:
        raise GaitrefError(problem)
    from rl.train import load_run_config

    cfg = TrainConfig.from_dict(load_run_config(Path(run))["train"])
    env_cfg = EnvConfig(**{**cfg.env.__dict__, "num_envs": 1, "episode_s": max(seconds, cfg.env.episode_s) + 1.0,
                           "threads": 1})
    env = MimicEnv(robot, ref, env_cfg, seed=cfg.seed)
    policy = load_policy(run, env, cfg)
    sole_z = env.batch.bind("site_xpos")
    sole = env.index.sole_site
    n = int(round(seconds / env.dt))
    obs = env.get_observations()
    v, contact, height, perf = [], [], [], []
    falls = 0
    with torch.inference_mode():
        for k in range(n):
            action = policy(obs)
            obs, _, done, extras = env.step(action)
            if frame_callback is not None:
                frame_callback(env, k)
            fell = bool(done[0]) and not bool(extras["time_outs"][0])
            falls += int(fell)
            qvel = env._qvel[0]
            v.append(np.r_[quat_rotate_inverse(env._qpos[:1, 3:7], qvel[None, :3])[0, :2], qvel[5]])
            z = sole_z[0, sole, 2]
            height.append(z.copy())
            contact.append(z < _CONTACT_Z)
            perf.append(env.step_means["performance"])
    v, contact, height = np.array(v), np.array(contact), np.array(height)
    touchdowns = sum(int(np.sum(~contact[:-1, f] & contact[1:, f])) for f in range(2))
    swing = ~contact
    clearance = float(np.mean([height[swing[:, f], f].max() for f in range(2) if swing[:, f].any()] or [0.0]))
    m = env.pop_step_means()
    return EvalReport(
        seconds=seconds, target=list(cfg.env.target), achieved=[float(x) for x in v.mean(axis=0)], falls=falls,
        step_frequency_hz=touchdowns / seconds, foot_clearance_m=clearance,
        double_support_fraction=float(np.mean(contact.all(axis=1))), mean_performance=m["performance"],
    )
