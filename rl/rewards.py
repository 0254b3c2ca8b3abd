"""Reward terms of the paper's Table 3, each a small pure function of a step's quantities.

Every function takes a :class:`StepQuantities` of batched arrays and returns ``(N,)`` rewards,
already multiplied by its coefficient and by dt as in the table. RBF(x, y, s2) = exp(-|x - y|^2 / s2).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class StepQuantities:
    """What the reward terms read, for N environments after one control step.

    Attributes:
        dt: control period [s].
        q, q_ref: imitated joint positions and their reference (N, ni) [rad].
        v_base: base linear velocity in the yaw-aligned base frame (N, 3) [m/s].
        w_base: base angular velocity in the base frame (N, 3) [rad/s].
        command: (vx*, vy*, wz*) (N, 3) or (3,) [m/s, m/s, rad/s].
        torque: actuator torques (N, nj) [N m]. qdd: joint accelerations (N, nj) [rad/s^2].
        action, last_action: policy outputs (N, na). height: base height (N,) [m].
        fall_height: [m].
    """

    dt: float
    q: np.ndarray
    q_ref: np.ndarray
    v_base: np.ndarray
    w_base: np.ndarray
    command: np.ndarray
    torque: np.ndarray
    qdd: np.ndarray
    action: np.ndarray
    last_action: np.ndarray
    height: np.ndarray
    fall_height: float


def rbf(x: np.ndarray, y: np.ndarray, sigma2: float) -> np.ndarray:
    """exp(-||x - y||^2 / sigma2) over the last axis (scalars: per element)."""
    d = np.asarray(x, dtype=float) - np.asarray(y, dtype=float)
    return np.exp(-np.sum(d * d, axis=-1) / sigma2)


def imitation_joint_pos(s: StepQuantities) -> np.ndarray:
    return 1.0 * s.dt * rbf(s.q, s.q_ref, 1.5)


def lin_vel_tracking(s: StepQuantities) -> np.ndarray:
    cmd = np.broadcast_to(s.command, s.v_base.shape)
    return 0.75 * s.dt * rbf(s.v_base[:, :2], cmd[:, :2], 0.16)


def ang_vel_tracking(s: StepQuantities) -> np.ndarray:
    cmd = np.broadcast_to(s.command, s.w_base.shape)
    return 0.25 * s.dt * rbf(s.w_base[:, 2:3], cmd[:, 2:3], 2.5)


def torque(s: StepQuantities) -> np.ndarray:
    return -1e-6 * s.dt * np.sum(s.torque**2, axis=1)


def joint_acc(s: StepQuantities) -> np.ndarray:
    return -2e-8 * s.dt * np.sum(s.qdd**2, axis=1)


def lin_vel_z(s: StepQuantities) -> np.ndarray:
    return -2e-2 * s.dt * s.v_base[:, 2] ** 2


def ang_vel_xy(s: StepQuantities) -> np.ndarray:
    return -2e-2 * s.dt * np.sum(s.w_base[:, :2] ** 2, axis=1)


def action_rate(s: StepQuantities) -> np.ndarray:
    return -1e-4 * s.dt * np.sum((s.action - s.last_action) ** 2, axis=1)


def alive(s: StepQuantities) -> np.ndarray:
    return np.where(s.height < s.fall_height, -50.0, 0.0)


Term = Callable[[StepQuantities], np.ndarray]

#: Table 3, grouped as in Eq. 1: imitation r^I, performance r^P, regularisation r^R, other r^O.
IMITATION: dict[str, Term] = {"joint_pos": imitation_joint_pos}
PERFORMANCE: dict[str, Term] = {"lin_vel": lin_vel_tracking, "ang_vel": ang_vel_tracking}
REGULARIZATION: dict[str, Term] = {
    "torque": torque, "joint_acc": joint_acc, "lin_vel_z": lin_vel_z, "ang_vel_xy": ang_vel_xy,
    "action_rate": action_rate,
}
OTHER: dict[str, Term] = {"alive": alive}


def r_star(dt: float) -> float:
    """R* = 1 dt: the common bound of r^I and r^P."""
    return 1.0 * dt


def group_sum(terms: dict[str, Term], s: StepQuantities) -> np.ndarray:
    """Sum of a group's terms, (N,)."""
    return sum((f(s) for f in terms.values()), start=np.zeros(len(s.height)))
