"""AdaMimic's weight function (Eq. 6) and the named strategies."""

from __future__ import annotations

import numpy as np
import pytest

from gaitref.errors import GaitrefError
from rl.rewards.weights import ADA_CAP, adamimic_weight, parse_weighting

R_STAR = 0.02  # 1 dt at 50 Hz

# (r^I / R*, r^P / R*, expected w^P), computed by hand from Eq. 6
TABLE = [
    (0.0, 0.0, 0.0),    # r^I <= r^P branch: w = r^P / R* = 0
    (0.2, 0.6, 0.6),    # imitation below performance: w = r^P / R*
    (0.5, 0.5, 0.5),    # equality takes the first branch
    (1.0, 1.0, 1.0),
    (0.3, 0.2, 0.36),   # (4*0.3 - 3*0.2)^2 = 0.6^2
    (0.6, 0.5, 0.81),   # (2.4 - 1.5)^2
    (0.5, 0.1, 1.5),    # (2.0 - 0.3)^2 = 2.89 -> capped at 1.5
    (1.0, 0.0, 1.5),    # 16 -> capped
    (0.1, 0.0, 0.16),   # (0.4)^2
]


@pytest.mark.parametrize("ri, rp, expected", TABLE)
def test_eq6_on_a_table_of_rewards(ri, rp, expected):
    """w^P matches Eq. 6 computed by hand, for both branches and the cap."""
    assert adamimic_weight(np.array([ri * R_STAR]), np.array([rp * R_STAR]), R_STAR)[0] == pytest.approx(expected)


def test_cap_is_one_and_a_half():
    """The second branch never exceeds 1.5, however large r^I is relative to r^P."""
    ri = np.linspace(0, 1, 101) * R_STAR
    w = adamimic_weight(ri, np.zeros_like(ri), R_STAR)
    assert ADA_CAP == 1.5 and w.max() == pytest.approx(1.5)


def test_weight_is_elementwise_over_environments():
    """A batch of (r^I, r^P) pairs gives the same as one pair at a time."""
    ri = np.array([t[0] for t in TABLE]) * R_STAR
    rp = np.array([t[1] for t in TABLE]) * R_STAR
    np.testing.assert_allclose(adamimic_weight(ri, rp, R_STAR), [t[2] for t in TABLE])


@pytest.mark.parametrize("name, adaptive, fixed", [
    ("ada", True, 0.0), ("dm0.2", False, 0.2), ("dm0.5", False, 0.5), ("dm0.8", False, 0.8), ("ni", False, 1.0),
    ("dm:0.35", False, 0.35), ("DM0.8", False, 0.8),
])
def test_strategies_by_name(name, adaptive, fixed):
    """Every paper strategy and the general dm:<w> parse to the right weight."""
    w = parse_weighting(name)
    assert w.adaptive is adaptive
    if not adaptive:
        np.testing.assert_allclose(w.performance_weight(np.zeros(3), np.zeros(3), R_STAR), fixed)


@pytest.mark.parametrize("name", ["adamimic", "dm1.5", "dm:", "", "dm-0.1"])
def test_unknown_strategies_are_errors(name):
    """Unknown names and weights outside [0, 1] raise with the valid choices."""
    with pytest.raises(GaitrefError, match="ada, dm0.2"):
        parse_weighting(name)
