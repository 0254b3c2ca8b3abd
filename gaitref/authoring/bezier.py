"""Piecewise fifth-order Bezier splines through keyframes (pure numpy).

Each segment between two knots is a quintic Bezier curve whose six control points are fixed
by position, velocity and acceleration at both ends, so a spline through knots with given
(p, v, a) is C2-continuous: position, velocity and acceleration match at every knot.
"""

from __future__ import annotations

from math import comb

import numpy as np

_DEG = 5


def hermite_to_bezier(
    p0: np.ndarray, v0: np.ndarray, a0: np.ndarray,
    p1: np.ndarray, v1: np.ndarray, a1: np.ndarray, h: float,
) -> np.ndarray:
    """Control points ``(6, d)`` of the quintic on ``[0, h]`` [s] with end states (p, v, a)."""
    return np.stack([
        p0,
        p0 + v0 * h / 5,
        p0 + 2 * v0 * h / 5 + a0 * h * h / 20,
        p1 - 2 * v1 * h / 5 + a1 * h * h / 20,
        p1 - v1 * h / 5,
        p1,
    ])


def _bernstein(n: int, s: np.ndarray) -> np.ndarray:
    """Bernstein basis of degree n at s, shape ``(len(s), n + 1)``."""
    i = np.arange(n + 1)
    coeff = np.array([comb(n, k) for k in i], dtype=float)
    return coeff * s[:, None] ** i * (1.0 - s[:, None]) ** (n - i)


class QuinticSpline:
    """A C2 piecewise-quintic spline through knots with prescribed derivatives.

    Args:
        t: knot times ``(K,)`` [s], strictly increasing.
        p: knot values ``(K, d)``.
        v: knot first derivatives ``(K, d)`` [units/s].
        a: knot second derivatives ``(K, d)`` [units/s^2].
    """

    def __init__(self, t: np.ndarray, p: np.ndarray, v: np.ndarray, a: np.ndarray) -> None:
        t = np.asarray(t, dtype=float)
        p, v, a = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (p, v, a))
        if t.ndim != 1 or len(t) < 2:
            raise ValueError("a spline needs at least two knot times")
        if not (p.shape == v.shape == a.shape and p.shape[0] == len(t)):
            raise ValueError(f"knot arrays disagree: t {t.shape}, p {p.shape}, v {v.shape}, a {a.shape}")
        if np.any(np.diff(t) <= 0):
            raise ValueError("knot times must be strictly increasing")
        self.t = t
        h = np.diff(t)
        self.control = np.stack([
            hermite_to_bezier(p[k], v[k], a[k], p[k + 1], v[k + 1], a[k + 1], h[k]) for k in range(len(h))
        ])  # (K-1, 6, d)
        self._h = h

    def __call__(self, t: np.ndarray, derivative: int = 0) -> np.ndarray:
        """Values ``(n, d)`` at times ``t`` [s] (clamped to the knot span); derivative 0, 1 or 2."""
        t = np.clip(np.atleast_1d(np.asarray(t, dtype=float)), self.t[0], self.t[-1])
        seg = np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, len(self._h) - 1)
        h = self._h[seg]
        s = (t - self.t[seg]) / h
        c = self.control[seg]  # (n, 6, d)
        if derivative == 0:
            return np.einsum("nk,nkd->nd", _bernstein(_DEG, s), c)
        if derivative == 1:
            dc = _DEG * np.diff(c, axis=1)
            return np.einsum("nk,nkd->nd", _bernstein(_DEG - 1, s), dc) / h[:, None]
        if derivative == 2:
            ddc = _DEG * (_DEG - 1) * np.diff(c, n=2, axis=1)
            return np.einsum("nk,nkd->nd", _bernstein(_DEG - 2, s), ddc) / (h * h)[:, None]
        raise ValueError(f"derivative must be 0, 1 or 2 (got {derivative})")
