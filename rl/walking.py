"""What "walks" means, and the deterministic evaluation that measures it.

:func:`evaluate_walking` runs a policy deterministically in a few environments for a few
seconds, each starting in the reference's state at a random phase of its steady cycle (no
resets: a robot that falls is counted and left out of the statistics from then on), and
measures the achieved velocity and the gait. :class:`WalkCriterion` holds the thresholds, in
one place; a policy **walks** when all of its checks pass:

- no fall, in any environment;
- |vx - vx*| <= max(0.05 m/s, 10 % of |vx*|), and the same for vy;
- |wz - wz*| <= 0.15 rad/s;
- step frequency (touch-downs per second, both feet, from the touch sensors) within +-30 % of
  the reference's (two touch-downs per gait cycle: 1 / step_period);
- mean swing clearance (the highest sole height of each swing) >= 50 % of the reference's swing height.

Training runs it every ``eval_interval`` iterations; ``gaitref eval`` runs the same function.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import torch

from gaitref.contacts import touchdowns_and_clearance
from gaitref.playback import SATURATION
from rl.env import MimicEnv


@dataclass(frozen=True)
class WalkCriterion:
    """Thresholds of "walks" (see the module docstring)."""

    velocity_abs_tol: float = 0.05  # [m/s]
    velocity_rel_tol: float = 0.10  # fraction of |v*|
    yaw_rate_tol: float = 0.15  # [rad/s]
    step_frequency_rel_tol: float = 0.30  # fraction of the reference's step frequency
    clearance_ratio: float = 0.50  # fraction of the reference's swing height

    def velocity_tol(self, commanded: float) -> float:
        """Allowed |v - v*| [m/s] for a commanded component v*."""
        return max(self.velocity_abs_tol, self.velocity_rel_tol * abs(commanded))


@dataclass
class WalkReport:
    """Result of one deterministic evaluation (see :func:`evaluate_walking`).

    Velocities are means over time and the environments that did not fall, in the base frame.
    """

    seconds: float
    envs: int
    falls: int
    target: list[float]
    achieved: list[float]
    step_frequency_hz: float
    reference_step_frequency_hz: float
    swing_clearance_m: float
    reference_swing_height_m: float
    double_support_fraction: float
    imitation_rms_rad: float
    envelope_fraction: float
    mean_abs_torque_nm: float
    peak_joint_speed_ratio: float
    walks: bool
    failed_checks: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def judge(report: WalkReport, criterion: WalkCriterion) -> list[str]:
    """The checks of ``criterion`` that ``report`` fails (empty: it walks)."""
    failed = []
    t, a = report.target, report.achieved
    if report.falls:
        failed.append(f"{report.falls} of {report.envs} fell")
    for i, name in enumerate(("vx", "vy")):
        tol = criterion.velocity_tol(t[i])
        if not abs(a[i] - t[i]) <= tol:
            failed.append(f"{name} {a[i]:+.3f} m/s vs {t[i]:+.3f} (tolerance {tol:.3f})")
    if not abs(a[2] - t[2]) <= criterion.yaw_rate_tol:
        failed.append(f"wz {a[2]:+.3f} rad/s vs {t[2]:+.3f} (tolerance {criterion.yaw_rate_tol:.2f})")
    f_ref = report.reference_step_frequency_hz
    if not abs(report.step_frequency_hz - f_ref) <= criterion.step_frequency_rel_tol * f_ref:
        failed.append(f"step frequency {report.step_frequency_hz:.2f} Hz vs the reference's {f_ref:.2f} Hz "
                      f"(+-{criterion.step_frequency_rel_tol * 100:.0f} %)")
    need = criterion.clearance_ratio * report.reference_swing_height_m
    if not report.swing_clearance_m >= need:
        failed.append(f"swing clearance {report.swing_clearance_m * 1000:.0f} mm < {need * 1000:.0f} mm")
    return failed


def evaluate_walking(env: MimicEnv, policy: Callable[[Any], torch.Tensor], seconds: float, *,
                     seed: int = 0, criterion: WalkCriterion | None = None,
                     frame_callback: Callable[[MimicEnv, int], None] | None = None) -> WalkReport:
    """Run ``policy`` (observations -> actions, deterministic) in every environment of ``env`` for
    ``seconds``, from the reference state at random phases; measure velocity, falls and gait.

    ``env`` should have an episode longer than ``seconds`` (no time-outs) and its own simulations
    (its state is reset here). ``frame_callback(env, k)`` is called after every control step.
    """
    criterion = criterion or WalkCriterion()
    n_env = env.num_envs
    env.rng = np.random.default_rng(seed)
    env.reset_envs(np.arange(n_env))
    env.pop_finished()
    env.pop_step_means()
    steps = max(1, int(round(seconds / env.dt)))
    idx = env.index
    alive = np.ones(n_env, dtype=bool)
    vel = np.zeros((steps, n_env, 3))
    contact = np.zeros((steps, n_env, 2), dtype=bool)
    height = np.zeros((steps, n_env, 2))
    err2 = np.zeros((steps, n_env))
    at_envelope = np.zeros((steps, n_env), dtype=bool)
    abs_torque = np.zeros((steps, n_env))
    speed_ratio = np.zeros((steps, n_env))
    valid = np.zeros((steps, n_env), dtype=bool)
    limit = env.model.actuator_forcerange[idx.actuator, 1]
    obs = env.get_observations()
    with torch.inference_mode():
        for k in range(steps):
            obs, _, done, extras = env.step(policy(obs))
            s = env.last_quantities
            fell = done.numpy() & ~extras["time_outs"].numpy()
            valid[k] = alive & ~fell
            vel[k] = np.concatenate([s.v_base[:, :2], s.w_base[:, 2:3]], axis=1)
            contact[k] = s.contact if s.contact is not None else False
            height[k] = s.foot_z if s.foot_z is not None else 0.0
            err2[k] = np.mean((s.q - s.q_ref) ** 2, axis=1)
            at_envelope[k] = np.any(np.abs(s.torque) >= SATURATION * limit, axis=1)
            abs_torque[k] = np.mean(np.abs(s.torque), axis=1)
            speed_ratio[k] = np.max(np.abs(s.qd) / env.robot.v_max, axis=1)
            alive &= ~fell
            if frame_callback is not None:
                frame_callback(env, k)
    ok = alive  # statistics over the robots that stayed up the whole time
    counts, peaks = touchdowns_and_clearance(contact[:, ok], height[:, ok])
    v = valid[:, :, None]
    achieved = (vel * v).sum(axis=(0, 1)) / max(1, int(valid.sum()))
    g = env.ref.gait
    report = WalkReport(
        seconds=steps * env.dt, envs=n_env, falls=int((~alive).sum()), target=[float(x) for x in env.command],
        achieved=[float(x) for x in achieved],
        step_frequency_hz=float(counts.mean() / (steps * env.dt)) if ok.any() else 0.0,
        reference_step_frequency_hz=1.0 / g.step_period,
        swing_clearance_m=float(np.mean(peaks)) if peaks else 0.0, reference_swing_height_m=g.swing_height,
        double_support_fraction=float(contact[:, ok].all(axis=2).mean()) if ok.any() else 0.0,
        imitation_rms_rad=float(np.sqrt(err2[valid].mean())) if valid.any() else float("nan"),
        envelope_fraction=float(at_envelope[valid].mean()) if valid.any() else 0.0,
        mean_abs_torque_nm=float(abs_torque[valid].mean()) if valid.any() else 0.0,
        peak_joint_speed_ratio=float(speed_ratio[valid].max()) if valid.any() else 0.0,
        walks=False,
    )
    report.failed_checks = judge(report, criterion)
    report.walks = not report.failed_checks
    return report
