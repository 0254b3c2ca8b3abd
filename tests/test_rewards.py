"""Reward terms of Table 3 on hand-made states."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rl import rewards as R

DT = 0.02


def quantities(**kw) -> R.StepQuantities:
    n = 2
    base = dict(
        dt=DT, q=np.zeros((n, 12)), q_ref=np.zeros((n, 12)), v_base=np.zeros((n, 3)), w_base=np.zeros((n, 3)),
        command=np.array([0.4, 0.0, 0.0]), torque=np.zeros((n, 20)), qdd=np.zeros((n, 20)),
        action=np.zeros((n, 20)), last_action=np.zeros((n, 20)), height=np.full(n, 0.37), fall_height=0.33,
    )
    base.update(kw)
    return R.StepQuantities(**base)


def test_rbf_matches_eq7():
    """RBF(x, y, s2) = exp(-|x - y|^2 / s2)."""
    assert R.rbf(np.array([1.0, 2.0]), np.array([0.0, 0.0]), 2.5) == pytest.approx(math.exp(-5 / 2.5))


def test_perfect_imitation_and_tracking_reach_r_star():
    """r^I and r^P both reach R* = 1 dt when the reference and the command are met exactly."""
    s = quantities(v_base=np.tile([0.4, 0.0, 0.0], (2, 1)))
    np.testing.assert_allclose(R.group_sum(R.IMITATION, s), R.r_star(DT))
    np.testing.assert_allclose(R.group_sum(R.PERFORMANCE, s), R.r_star(DT))


def test_imitation_uses_sigma2_of_one_and_a_half():
    """An offset of 0.5 rad on each of 12 joints gives 1 dt exp(-3 / 1.5)."""
    s = quantities(q=np.full((2, 12), 0.5))
    np.testing.assert_allclose(R.imitation_joint_pos(s), DT * math.exp(-3.0 / 1.5))


def test_velocity_tracking_coefficients():
    """Standing still against a 0.4 m/s command: 0.75 dt exp(-0.16/0.16) + 0.25 dt (yaw met)."""
    s = quantities()
    np.testing.assert_allclose(R.lin_vel_tracking(s), 0.75 * DT * math.exp(-1.0))
    np.testing.assert_allclose(R.ang_vel_tracking(s), 0.25 * DT)
    s = quantities(w_base=np.tile([0.0, 0.0, 1.0], (2, 1)))
    np.testing.assert_allclose(R.ang_vel_tracking(s), 0.25 * DT * math.exp(-1.0 / 2.5))


def test_regularisation_terms_have_table3_coefficients():
    """Each penalty equals its coefficient x dt x the squared quantity."""
    s = quantities(torque=np.full((2, 20), 2.0), qdd=np.full((2, 20), 10.0), v_base=np.tile([0.0, 0.0, 0.5], (2, 1)),
                   w_base=np.tile([1.0, 2.0, 0.0], (2, 1)), action=np.ones((2, 20)))
    np.testing.assert_allclose(R.torque(s), -1e-6 * DT * 20 * 4.0)
    np.testing.assert_allclose(R.joint_acc(s), -2e-8 * DT * 20 * 100.0)
    np.testing.assert_allclose(R.lin_vel_z(s), -2e-2 * DT * 0.25)
    np.testing.assert_allclose(R.ang_vel_xy(s), -2e-2 * DT * 5.0)
    np.testing.assert_allclose(R.action_rate(s), -1e-4 * DT * 20.0)
    assert all(np.all(f(s) <= 0) for f in R.REGULARIZATION.values())


def test_alive_is_minus_fifty_below_the_fall_height_only():
    """-50 when h < 0.33 m, else 0."""
    s = quantities(height=np.array([0.329, 0.331]))
    np.testing.assert_array_equal(R.alive(s), [-50.0, 0.0])


def test_imitation_and_performance_stay_within_zero_and_r_star():
    """Eq. 4: 0 <= r^I, r^P <= R* for any state."""
    rng = np.random.default_rng(0)
    for _ in range(20):
        s = quantities(q=rng.normal(size=(2, 12)), v_base=rng.normal(size=(2, 3)), w_base=rng.normal(size=(2, 3)))
        for group in (R.IMITATION, R.PERFORMANCE):
            r = R.group_sum(group, s)
            assert np.all(r >= 0) and np.all(r <= R.r_star(DT) + 1e-15)
