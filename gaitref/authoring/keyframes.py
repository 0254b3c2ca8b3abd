"""Critical frames of a casual gait, and the task-space path interpolated through them.

Following the paper's "Gait References": the body moves at the commanded twist at a fixed
height; each step has three critical frames for its swing foot (lift-off, apex, touch-down)
and two for the body (at lift-off and at touch-down); the feet follow symmetric trajectories
and the first step is a half step. Fifth-order Bezier splines (:mod:`gaitref.authoring.bezier`)
interpolate the frames.

Conventions: world frame x forward (at t = 0), y left, z up; yaw about z [rad]. The steady
body pose ``b(t)`` integrates the body-frame command (vx, vy, wz) from the origin. Each foot is
placed so that the body passes over it (offset sideways by :func:`stance_half_width`: half of
``foot_spacing``, widened by half a step's lateral travel so that a sideways walk never brings the
feet closer than ``foot_spacing``) at the middle of its stance; both feet start side by side at the
first stance foot's place, which makes the first swing exactly half as long as the steady ones.
The body starts at rest, centred between the feet, and joins ``b(t)`` at the end of the first
step, so the first frame is a standing posture.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gaitref.authoring.bezier import QuinticSpline
from gaitref.authoring.gait import GaitParams

BODY, LEFT, RIGHT = 0, 1, 2
LIFT_OFF, APEX, TOUCH_DOWN, BODY_KNOT = 0, 1, 2, 3
KEYFRAME_COLUMNS = ("time", "part", "kind", "x", "y", "z", "yaw")
PART_NAMES = {BODY: "body", LEFT: "left_foot", RIGHT: "right_foot"}
KIND_NAMES = {LIFT_OFF: "lift-off", APEX: "apex", TOUCH_DOWN: "touch-down", BODY_KNOT: "body"}

# Min-jerk shape: a quintic from rest to rest has peak velocity 1.875 * distance / duration
# at mid-swing, with zero acceleration there.
_MINJERK_PEAK = 1.875
# Vertical acceleration at the apex of the rest-to-rest bump 64 h s^3 (1 - s)^3: -24 h / T^2.
_APEX_ACC = -24.0


def body_pose(p: GaitParams, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Planar body pose, velocity and acceleration at times ``t`` (n,) [s].

    Returns three ``(n, 3)`` arrays of (x [m], y [m], yaw [rad]) and their first and second
    time derivatives, in the world frame.
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    yaw = p.wz * t
    c, s = np.cos(yaw), np.sin(yaw)
    if abs(p.wz) < 1e-9:
        dx, dy = p.vx * t, p.vy * t
    else:  # closed-form integral of R(wz t) [vx, vy]
        dx = (np.sin(yaw) * p.vx + (np.cos(yaw) - 1.0) * p.vy) / p.wz
        dy = ((1.0 - np.cos(yaw)) * p.vx + np.sin(yaw) * p.vy) / p.wz
    vel = np.stack([c * p.vx - s * p.vy, s * p.vx + c * p.vy, np.full_like(t, p.wz)], axis=1)
    acc = np.stack([-p.wz * vel[:, 1], p.wz * vel[:, 0], np.zeros_like(t)], axis=1)
    return np.stack([dx, dy, yaw], axis=1), vel, acc


def stance_half_width(p: GaitParams) -> float:
    """The sideways offset of each foot from the body's path [m]: half of ``foot_spacing``, widened by half a
    step's lateral travel, ``|vy| * step_period / 2``.

    Each foot is placed beside the body at the middle of its stance, and the two stances' middles are one step
    period apart, so the feet's sideways gap swings by ``|vy| * step_period`` either way of twice this offset. With
    the widening the trailing foot closes to ``foot_spacing`` and the leading foot opens to ``foot_spacing +
    2 |vy| step_period``; without it the trailing foot would close to ``foot_spacing - |vy| step_period`` (at
    vy = 0.15 m/s MOS's legs would pass up to 15 mm through each other in a third of the cycle)."""
    return 0.5 * p.foot_spacing + 0.5 * abs(p.vy) * p.step_period


def _foot_place(p: GaitParams, t_mid: float, side: int) -> np.ndarray:
    """(x, y, z, yaw) of a foot whose stance midpoint is ``t_mid``."""
    pose, _, _ = body_pose(p, np.array([t_mid]))
    x, y, yaw = pose[0]
    lateral = (1.0 if side == LEFT else -1.0) * stance_half_width(p)
    return np.array([x - np.sin(yaw) * lateral, y + np.cos(yaw) * lateral, 0.0, yaw])


def body_knots(p: GaitParams) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Body critical frames: times ``(K,)`` and planar pose, velocity, acceleration ``(K, 3)``.

    At t = 0 the body rests between the feet (the steady pose at T_ss / 2, zero velocity); from
    the end of the first step on it follows the steady path, with knots at every lift-off and
    touch-down.
    """
    T, Tss = p.step_period, p.single_support_time
    n_steps = 2 * int(p.cycles)
    k = np.arange(1, n_steps)
    t = np.unique(np.concatenate([k * T, k * T + Tss, [n_steps * T]]))
    pose, vel, acc = body_pose(p, t)
    start, _, _ = body_pose(p, np.array([Tss / 2]))
    zero = np.zeros((1, 3))
    return (np.concatenate([[0.0], t]), np.vstack([start, pose]), np.vstack([zero, vel]), np.vstack([zero, acc]))


def first_swing_side(p: GaitParams) -> int:
    """The foot that steps first: toward the lateral command, else toward the turn, else left."""
    if p.vy < 0 or (p.vy == 0 and p.wz < 0):
        return RIGHT
    return LEFT


@dataclass(frozen=True)
class Keyframes:
    """The critical frames of a reference.

    Attributes:
        table: ``(K, 7)`` rows of :data:`KEYFRAME_COLUMNS`: time [s], part (0 body, 1 left,
            2 right foot), kind (0 lift-off, 1 apex, 2 touch-down, 3 body), x, y, z [m], yaw [rad].
        swings: ``(S, 4)`` rows (side, lift-off time [s], touch-down time [s], step index).
    """

    table: np.ndarray
    swings: np.ndarray


def plan_keyframes(p: GaitParams) -> Keyframes:
    """Critical frames for ``2 * cycles`` steps of the commanded walk."""
    T, Tss = p.step_period, p.single_support_time
    n_steps = 2 * int(p.cycles)
    first = first_swing_side(p)
    other = RIGHT if first == LEFT else LEFT
    # Side by side at the first stance foot's place, so the first swing is a half step.
    place = {side: _foot_place(p, Tss / 2, side) for side in (LEFT, RIGHT)}
    rows: list[list[float]] = []
    swings: list[list[float]] = []
    for side in (LEFT, RIGHT):
        rows.append([0.0, side, TOUCH_DOWN, *place[side]])
    for k in range(n_steps):
        side = first if k % 2 == 0 else other
        t0, t1 = k * T, k * T + Tss
        start, target = place[side], _foot_place(p, (k + 1) * T + Tss / 2, side)
        apex = 0.5 * (start + target)
        apex[2] = p.swing_height
        rows += [[t0, side, LIFT_OFF, *start], [t0 + Tss / 2, side, APEX, *apex], [t1, side, TOUCH_DOWN, *target]]
        swings.append([side, t0, t1, k])
        place[side] = target
    body_t, pose, _, _ = body_knots(p)
    for t, (x, y, yaw) in zip(body_t, pose, strict=True):
        rows.append([t, BODY, BODY_KNOT, x, y, p.body_height, yaw])
    table = np.array(rows, dtype=float)
    table = table[np.lexsort((table[:, 1], table[:, 0]))]
    # The t = 0 rows of the first swing foot duplicate its lift-off; keep the lift-off.
    drop = (table[:, 0] == 0) & (table[:, 1] == first) & (table[:, 2] == TOUCH_DOWN)
    return Keyframes(table=table[~drop], swings=np.array(swings, dtype=float))


@dataclass(frozen=True)
class TaskPath:
    """Body and foot trajectories sampled at the reference rate.

    Attributes:
        time: ``(n,)`` [s].
        base_pos: ``(n, 3)`` world position of the base [m].
        base_yaw: ``(n,)`` [rad]; roll and pitch are zero.
        base_lin_vel: ``(n, 3)`` world linear velocity of the base [m/s].
        base_ang_vel: ``(n, 3)`` world angular velocity of the base [rad/s].
        foot_pos: ``(n, 2, 3)`` world positions of the left and right soles [m].
        foot_yaw: ``(n, 2)`` [rad]; the feet stay flat.
        contact: ``(n, 2)`` True while a foot is in stance.
        phase: ``(n,)`` gait-cycle phase in [0, 1).
    """

    time: np.ndarray
    base_pos: np.ndarray
    base_yaw: np.ndarray
    base_lin_vel: np.ndarray
    base_ang_vel: np.ndarray
    foot_pos: np.ndarray
    foot_yaw: np.ndarray
    contact: np.ndarray
    phase: np.ndarray


def _foot_spline(p: GaitParams, kf: Keyframes, side: int) -> QuinticSpline:
    rows = kf.table[kf.table[:, 1] == side]
    t, pos = rows[:, 0], rows[:, 3:7]
    vel, acc = np.zeros_like(pos), np.zeros_like(pos)
    Tss = p.single_support_time
    apex = rows[:, 2] == APEX
    for i in np.flatnonzero(apex):
        delta = pos[i + 1] - pos[i - 1]
        vel[i, [0, 1, 3]] = _MINJERK_PEAK * delta[[0, 1, 3]] / Tss
        acc[i, 2] = _APEX_ACC * p.swing_height / Tss**2
    end = p.duration
    if t[-1] < end:
        t, pos = np.append(t, end), np.vstack([pos, pos[-1]])
        vel, acc = np.vstack([vel, np.zeros(4)]), np.vstack([acc, np.zeros(4)])
    return QuinticSpline(t, pos, vel, acc)


def _body_spline(p: GaitParams) -> QuinticSpline:
    return QuinticSpline(*body_knots(p))


def interpolate(p: GaitParams, kf: Keyframes) -> TaskPath:
    """Sample the splines through the keyframes at ``p.dt`` for ``p.duration`` seconds."""
    n = p.n_frames
    time = np.arange(n) * p.dt
    body = _body_spline(p)
    pose, vel = body(time), body(time, 1)
    feet = [_foot_spline(p, kf, side) for side in (LEFT, RIGHT)]
    foot = np.stack([f(time) for f in feet], axis=1)  # (n, 2, 4)
    contact = np.ones((n, 2), dtype=bool)
    for side, t0, t1, _ in kf.swings:
        contact[(time > t0 + 1e-9) & (time < t1 - 1e-9), int(side) - 1] = False
    base_pos = np.column_stack([pose[:, 0], pose[:, 1], np.full(n, p.body_height)])
    return TaskPath(
        time=time,
        base_pos=base_pos,
        base_yaw=pose[:, 2],
        base_lin_vel=np.column_stack([vel[:, 0], vel[:, 1], np.zeros(n)]),
        base_ang_vel=np.column_stack([np.zeros(n), np.zeros(n), vel[:, 2]]),
        foot_pos=foot[:, :, :3],
        foot_yaw=foot[:, :, 3],
        contact=contact,
        phase=(np.arange(n) % p.frames_per_cycle) / p.frames_per_cycle,
    )
