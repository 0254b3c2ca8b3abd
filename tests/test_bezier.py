"""Quintic Bezier splines: interpolation and C2 continuity."""

from __future__ import annotations

import numpy as np
import pytest

from gaitref.authoring.bezier import QuinticSpline, hermite_to_bezier


def _random_spline(seed: int, d: int = 3) -> tuple[QuinticSpline, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.05, 0.5, size=7))
    p, v, a = (rng.normal(size=(7, d)) for _ in range(3))
    return QuinticSpline(t, p, v, a), t, p, v, a


@pytest.mark.parametrize("seed", range(5))
def test_spline_passes_through_knots_with_their_derivatives(seed):
    """Position, velocity and acceleration at each knot are the prescribed ones."""
    s, t, p, v, a = _random_spline(seed)
    np.testing.assert_allclose(s(t), p, atol=1e-9)
    np.testing.assert_allclose(s(t, 1), v, atol=1e-7)
    np.testing.assert_allclose(s(t, 2), a, atol=1e-5)


@pytest.mark.parametrize("seed", range(5))
def test_spline_is_c2_continuous_across_knots(seed):
    """Left and right limits of p, v and a agree at interior knots."""
    s, t, *_ = _random_spline(seed)
    eps = 1e-10
    for k in t[1:-1]:
        for der, tol in ((0, 1e-8), (1, 1e-6), (2, 1e-3)):
            np.testing.assert_allclose(s(np.array([k - eps]), der), s(np.array([k + eps]), der), atol=tol)


def test_derivatives_match_finite_differences():
    """The analytic first and second derivatives equal numerical ones inside segments."""
    s, t, *_ = _random_spline(42)
    tt = np.linspace(t[0] + 1e-3, t[-1] - 1e-3, 200)
    h = 1e-5
    np.testing.assert_allclose(s(tt, 1), (s(tt + h) - s(tt - h)) / (2 * h), atol=1e-4)
    np.testing.assert_allclose(s(tt, 2), (s(tt + h, 1) - s(tt - h, 1)) / (2 * h), atol=1e-2)


def test_rest_to_rest_segment_between_equal_points_is_constant():
    """Equal end points with zero velocity and acceleration give a constant segment (stance)."""
    p = np.array([[1.0, 2.0], [1.0, 2.0]])
    s = QuinticSpline(np.array([0.0, 1.0]), p, np.zeros((2, 2)), np.zeros((2, 2)))
    np.testing.assert_allclose(s(np.linspace(0, 1, 11)), np.tile([1.0, 2.0], (11, 1)))


def test_hermite_control_points_are_a_quintic_bezier():
    """Six control points; the curve starts and ends at the end points."""
    c = hermite_to_bezier(np.zeros(1), np.ones(1), np.zeros(1), np.ones(1), np.zeros(1), np.zeros(1), 2.0)
    assert c.shape == (6, 1)
    assert c[0, 0] == 0 and c[-1, 0] == 1


@pytest.mark.parametrize(
    "t", [np.array([0.0]), np.array([0.0, 0.0]), np.array([1.0, 0.5])],
)
def test_bad_knot_times_are_rejected(t):
    """Fewer than two knots or non-increasing times raise ValueError."""
    z = np.zeros((len(t), 1))
    with pytest.raises(ValueError):
        QuinticSpline(t, z, z, z)
