"""The deterministic walking evaluation that training runs every few iterations and ``gaitref eval`` runs.

:func:`evaluate_walking` runs a policy deterministically in a few environments for a few
seconds (no resets: a robot that falls is counted and left out of the statistics from then on),
records velocity and gait samples, and judges them by :class:`gaitref.criterion.WalkCriterion`
(the thresholds of "walks", in one place).

Start states cover the whole steady cycle: robot i of n starts at the reference's frame
floor((i + u) fpc / n), u drawn from the seed (stratified, so no two robots share a part of the cycle),
and its joints and joint velocities are perturbed by up to :data:`START_JOINT_RAD` and
:data:`START_JOINT_VEL_RADPS` (uniform, from the seed). A ``confirmation`` shifts the strata by half
of one, so its robots start between the first evaluation's, and draws its own perturbations: no state
the first evaluation tested is tested again.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import torch

from gaitref.criterion import Samples, WalkCriterion, WalkReport, judge, summarize
from rl.env.mimic import MimicEnv

__all__ = ["WalkCriterion", "WalkReport", "evaluate_walking", "judge", "record_step", "start_phases"]

#: Largest perturbation of each joint's position [rad] and velocity [rad/s] at an evaluation's start.
START_JOINT_RAD = 0.02
START_JOINT_VEL_RADPS = 0.2


def start_phases(n: int, frames: int, u: float, *, confirmation: bool = False) -> np.ndarray:
    """Start frames of ``n`` robots over a cycle of ``frames``: stratified, robot i at floor((i + u') frames / n)
    with u' = u (in [0, 1)), shifted by half a stratum for a confirmation."""
    offset = (u + (0.5 if confirmation else 0.0)) % 1.0
    return (np.floor((np.arange(n) + offset) * frames / n).astype(np.int64)) % frames


def record_step(rec: Samples, k: int, env: MimicEnv, alive: np.ndarray) -> None:
    """Store step ``k`` of every robot of ``env`` (its last step's quantities) in ``rec``; ``alive``: not fallen yet."""
    s = env.last_quantities
    rec.record(k, up=alive.copy(), v_base=s.v_base, w_base=s.w_base, contact=s.contact, foot_z=s.foot_z, q=s.q,
               q_ref=s.q_ref, torque=s.torque, torque_limit=env.model.actuator_forcerange[env.index.actuator, 1],
               qd=s.qd, v_max=env.robot.v_max, foot_xy=s.foot_xy,
               base_quat_wxyz=env._qpos[:, 3:7])


def evaluate_walking(env: MimicEnv, policy: Callable[[Any], torch.Tensor], seconds: float, *,
                     seed: int = 0, confirmation: bool = False, criterion: WalkCriterion | None = None,
                     frame_callback: Callable[[MimicEnv, int], None] | None = None, at_rest: bool = False,
                     judged_from_s: float = 0.0) -> WalkReport:
    """Run ``policy`` (observations -> actions, deterministic) in every environment of ``env`` for
    ``seconds``, from perturbed reference states over the whole cycle (see the module docstring);
    measure velocity, falls and gait.

    ``at_rest``: the robots start standing still (the reference's posture, every velocity zero) instead of
    with the reference's velocities. ``judged_from_s``: velocity and gait are judged on the samples from
    then on (a start or a push to recover from first); a fall at any time still counts.

    ``env`` should have an episode longer than ``seconds`` (no time-outs) and its own simulations
    (its state is reset here); with a command box every robot holds ``env.command`` (the run's
    target). ``frame_callback(env, k)`` is called after every control step.
    """
    n_env = env.num_envs
    if env.box is not None:
        env.hold_commands(env.command)
    env.reseed(seed)
    ids = np.arange(n_env)
    env.reset_envs(ids, phases=start_phases(n_env, env.fpc, float(env.rng.random()), confirmation=confirmation))
    nj = env.robot.nj
    env.perturb_joints(ids, env.rng.uniform(-START_JOINT_RAD, START_JOINT_RAD, (n_env, nj)),
                       env.rng.uniform(-START_JOINT_VEL_RADPS, START_JOINT_VEL_RADPS, (n_env, nj)))
    if at_rest:
        env.hold_still(ids)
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
    k0 = min(steps - 1, max(0, int(round(judged_from_s / env.dt))))
    if k0:
        rec = rec.since(k0)
    return summarize(rec, dt=env.dt, target=env.command, step_period_s=env.step_period_s,
                     swing_height_m=env.swing_height_m, double_support=env.double_support,
                     criterion=criterion, mass_kg=float(env.model.body_mass.sum()))
