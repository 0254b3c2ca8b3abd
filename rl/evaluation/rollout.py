"""The deterministic walking evaluation that training runs every few iterations and ``gaitref eval`` runs.

:func:`evaluate_walking` runs a policy deterministically in a few environments for a few
seconds, each starting in the reference's state at a random phase of its steady cycle (no
resets: a robot that falls is counted and left out of the statistics from then on), records
velocity and gait samples, and judges them by :class:`gaitref.criterion.WalkCriterion` (the
thresholds of "walks", in one place).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import torch

from gaitref.criterion import Samples, WalkCriterion, WalkReport, judge, summarize
from rl.env.mimic import MimicEnv

__all__ = ["WalkCriterion", "WalkReport", "evaluate_walking", "judge", "record_step"]


def record_step(rec: Samples, k: int, env: MimicEnv, alive: np.ndarray) -> None:
    """Store step ``k`` of every robot of ``env`` (its last step's quantities) in ``rec``; ``alive``: not fallen yet."""
    s = env.last_quantities
    rec.record(k, up=alive.copy(), v_base=s.v_base, w_base=s.w_base, contact=s.contact, foot_z=s.foot_z, q=s.q,
               q_ref=s.q_ref, torque=s.torque, torque_limit=env.model.actuator_forcerange[env.index.actuator, 1],
               qd=s.qd, v_max=env.robot.v_max)


def evaluate_walking(env: MimicEnv, policy: Callable[[Any], torch.Tensor], seconds: float, *,
                     seed: int = 0, criterion: WalkCriterion | None = None,
                     frame_callback: Callable[[MimicEnv, int], None] | None = None) -> WalkReport:
    """Run ``policy`` (observations -> actions, deterministic) in every environment of ``env`` for
    ``seconds``, from the reference state at random phases; measure velocity, falls and gait.

    ``env`` should have an episode longer than ``seconds`` (no time-outs) and its own simulations
    (its state is reset here); with a command box every robot holds ``env.command`` (the run's
    target). ``frame_callback(env, k)`` is called after every control step.
    """
    n_env = env.num_envs
    if env.box is not None:
        env.hold_commands(env.command)
    env.reseed(seed)
    env.reset_envs(np.arange(n_env))
    env.pop_finished()
    env.pop_step_means()
    steps = max(1, int(round(seconds / env.dt)))
    alive = np.ones(n_env, dtype=bool)
    rec = Samples.empty(steps, n_env)
    obs = env.get_observations()
    with torch.inference_mode():
        for k in range(steps):
            obs, _, done, extras = env.step(policy(obs))
            alive &= ~(done.numpy() & ~extras["time_outs"].numpy())
            record_step(rec, k, env, alive)
            if frame_callback is not None:
                frame_callback(env, k)
    return summarize(rec, dt=env.dt, target=env.command, step_period_s=env.step_period_s,
                     swing_height_m=env.swing_height_m,
                     criterion=criterion, mass_kg=float(env.model.body_mass.sum()))
