"""Rotation helpers shared by the library and training (quaternion conventions in the names).

MuJoCo stores quaternions as ``[w, x, y, z]`` (``_wxyz``), Pinocchio and reference files as
``[x, y, z, w]`` (``_xyzw``).
"""

from __future__ import annotations

import math

import numpy as np


def quat_rotate_inverse(q_wxyz: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate world vectors ``v`` (N, 3) into the frames of unit quaternions ``q_wxyz`` (N, 4)."""
    w = q_wxyz[:, :1]
    u = q_wxyz[:, 1:]
    t = 2.0 * np.cross(u, v)
    return v - w * t + np.cross(u, t)


def quat_wxyz_to_rpy(q: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw [rad] (intrinsic z-y-x) of one quaternion ``[w, x, y, z]``."""
    w, x, y, z = q
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return np.array([roll, pitch, yaw])


def yaw_of_quat_wxyz(q: np.ndarray) -> np.ndarray:
    """Yaw [rad] (intrinsic z-y-x, as :func:`quat_wxyz_to_rpy`) of unit quaternions ``q`` (..., 4) [w, x, y, z]."""
    w, x, y, z = (q[..., i] for i in range(4))
    return np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def yaw_quat_xyzw(yaw: np.ndarray) -> np.ndarray:
    """Quaternions ``(n, 4)`` [qx, qy, qz, qw] of rotations by ``yaw`` (n,) [rad] about z."""
    yaw = np.asarray(yaw, dtype=float)
    return np.stack([np.zeros_like(yaw), np.zeros_like(yaw), np.sin(yaw / 2), np.cos(yaw / 2)], axis=-1)


def rot_z(yaw: np.ndarray) -> np.ndarray:
    """Rotation matrices ``(..., 3, 3)`` about z by ``yaw`` [rad]."""
    yaw = np.asarray(yaw, dtype=float)
    c, s = np.cos(yaw), np.sin(yaw)
    R = np.zeros((*yaw.shape, 3, 3))
    R[..., 0, 0], R[..., 0, 1], R[..., 1, 0], R[..., 1, 1], R[..., 2, 2] = c, -s, s, c, 1.0
    return R


def rpy_to_quat_wxyz(rpy: np.ndarray) -> np.ndarray:
    """Quaternions ``(n, 4)`` [w, x, y, z] of roll, pitch, yaw ``(n, 3)`` [rad] (intrinsic z-y-x, the inverse of
    :func:`quat_wxyz_to_rpy`)."""
    from scipy.spatial.transform import Rotation

    xyzw = Rotation.from_euler("xyz", np.atleast_2d(np.asarray(rpy, dtype=float))).as_quat()
    return xyzw[:, [3, 0, 1, 2]]
