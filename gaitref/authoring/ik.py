"""Inverse kinematics: joint trajectories that realise the keyframed body and foot paths.

Damped least squares with Pinocchio on the floating base and both sole frames. The base pose
is prescribed by the reference (fixed height, zero roll and pitch, commanded yaw), so the
floating-base coordinates are set, not solved, and each frame reduces to two independent
leg problems (a 6-D sole pose from the leg's n joints), solved together as a batch: a Newton step
where n = 6, damped least squares otherwise (n = 7: the least-norm step of a redundant leg; n = 5:
the least-squares step, exact where the pose is reachable, e.g. a leg without hip yaw walking
straight). Frames are warm-started from the previous
solution extrapolated one frame ahead. Joint limits are enforced on every iterate; a frame
whose targets cannot be met within tolerance raises :class:`~gaitref.errors.IKError`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from gaitref.authoring.keyframes import TaskPath
from gaitref.errors import IKError
from gaitref.robot import Robot
from gaitref.rotations import rot_z, yaw_quat_xyzw


@dataclass(frozen=True)
class IKSettings:
    """Solver settings.

    Attributes:
        tolerance: convergence threshold on the max-norm task error ([m] and [rad]).
        max_iterations: iterations per frame before the frame counts as unreachable.
        damping: Levenberg-Marquardt damping of the least-squares step [-].
    """

    tolerance: float = 1e-5
    max_iterations: int = 40
    damping: float = 1e-8


@dataclass(frozen=True)
class IKSolution:
    """Joint positions ``q`` ``(n, nj)`` [rad], per-frame max-norm residual ``(n,)`` and iterations ``(n,)``."""

    q: np.ndarray
    residual: np.ndarray
    iterations: np.ndarray


def _step(J: np.ndarray, e: np.ndarray, damping: float) -> np.ndarray:
    """Joint step ``(2, n)`` for two ``6 x n`` leg Jacobians ``J`` and pose errors ``e`` ``(2, 6)``."""
    n = J.shape[2]
    if n == 6:
        try:
            dq = np.linalg.solve(J, e[:, :, None])[:, :, 0]
            if np.abs(dq).max() < 0.5:
                return dq
        except np.linalg.LinAlgError:
            pass
    JT = np.transpose(J, (0, 2, 1))  # damped least squares: near a singularity, or n != 6
    lam = max(damping, 1e-4) if n == 6 else max(damping, 1e-8)
    if n > 6:  # redundant: the least-norm step
        return (JT @ np.linalg.solve(J @ JT + lam * np.eye(6), e[:, :, None]))[:, :, 0]
    return np.linalg.solve(JT @ J + lam * np.eye(n), JT @ e[:, :, None])[:, :, 0]


def solve_path(robot: Robot, path: TaskPath, settings: IKSettings | None = None) -> IKSolution:
    """Joint trajectory realising ``path`` on ``robot``; raises IKError at the first unreachable frame."""
    s = settings or IKSettings()
    model, data = robot.model, robot.data
    n = len(path.time)
    q_idx = 7 + robot.leg_index  # (2, n) configuration indices of the leg joints
    v_idx = 6 + robot.leg_index  # (2, n) velocity indices
    lo, hi = robot.q_min[robot.leg_index], robot.q_max[robot.leg_index]
    feet = robot.sole_frame_ids
    local = pin.ReferenceFrame.LOCAL
    quat = yaw_quat_xyzw(path.base_yaw)
    q = robot.configuration(path.base_pos[0], quat[0], robot.q_nominal)
    out = np.empty((n, robot.nj))
    residual = np.empty(n)
    iterations = np.zeros(n, dtype=np.int64)
    e = np.empty((2, 6))
    J = np.empty((2, 6, robot.leg_index.shape[1]))
    legs = robot.leg_index
    R_feet = rot_z(path.foot_yaw)  # (n, 2, 3, 3)
    for k in range(n):
        q[:3] = path.base_pos[k]
        q[3:7] = quat[k]
        if k >= 3:  # quadratic predictor from the last three solutions
            q[q_idx] = np.clip(3 * out[k - 1, legs] - 3 * out[k - 2, legs] + out[k - 3, legs], lo, hi)
        T_des = [pin.SE3(R_feet[k, i], path.foot_pos[k, i]) for i in range(2)]
        err = np.inf
        best: tuple[float, np.ndarray, np.ndarray] = (np.inf, e, q)
        for it in range(s.max_iterations + 1):
            pin.computeJointJacobians(model, data, q)
            for i in range(2):  # error twist in the sole frame: log(oMf^-1 * T_des)
                e[i] = pin.log6(pin.updateFramePlacement(model, data, feet[i]).actInv(T_des[i])).vector
            err = float(np.abs(e).max())
            if it >= 3 and err < best[0]:  # only slow frames need the best iterate kept
                best = (err, e.copy(), q.copy())
            if err < s.tolerance or it == s.max_iterations:
                break
            for i in range(2):
                J[i] = pin.getFrameJacobian(model, data, feet[i], local)[:, v_idx[i]]
            q[q_idx] = np.minimum(np.maximum(q[q_idx] + _step(J, e, s.damping), lo), hi)
            iterations[k] = it + 1
        if not err < s.tolerance:  # also catches NaN, for which every comparison is false
            err, e, q = best
            which = "left" if np.abs(e[0]).max() >= np.abs(e[1]).max() else "right"
            leg = 0 if which == "left" else 1
            pos_err = float(np.linalg.norm(e[leg, :3]))
            rot_err = float(np.linalg.norm(e[leg, 3:]))
            at_lo, at_hi = np.isclose(q[q_idx[leg]], lo[leg]), np.isclose(q[q_idx[leg]], hi[leg])
            names = [robot.spec.left_leg, robot.spec.right_leg][leg]
            limits = tuple((names[j], "lower" if at_lo[j] else "upper", float((lo if at_lo[j] else hi)[leg][j]))
                           for j in np.flatnonzero(at_lo | at_hi))
            why = f" ({', '.join(n for n, _, _ in limits)} at its limit)" if limits else ""
            raise IKError(
                f"{which} foot target out of reach at frame {k} (t = {path.time[k]:.2f} s): "
                f"misses by {pos_err * 1000:.1f} mm and {np.degrees(rot_err):.1f} deg{why}",
                frame=k, time=float(path.time[k]), residual=err, limits=limits,
            )
        out[k] = q[7:]
        residual[k] = err
    return IKSolution(q=out, residual=residual, iterations=iterations)
