"""Reward terms and their scales: Table 3 is the paper preset, pinned here on hand-made states."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gaitref.errors import ConfigError
from rl.rewards import terms as R

DT = 0.02
PAPER = R.paper_rewards()


def quantities(**kw) -> R.StepQuantities:
    n = 2
    base = dict(
        dt=DT, q=np.zeros((n, 12)), q_ref=np.zeros((n, 12)), v_base=np.zeros((n, 3)), w_base=np.zeros((n, 3)),
        command=np.array([0.4, 0.0, 0.0]), torque=np.zeros((n, 20)), qdd=np.zeros((n, 20)),
        action=np.zeros((n, 20)), last_action=np.zeros((n, 20)), height=np.full(n, 0.37), fall_height=0.33,
        foot_z=np.zeros((n, 2)), foot_z_ref=np.zeros((n, 2)), contact=np.ones((n, 2), bool),
        contact_ref=np.ones((n, 2), bool),
    )
    base.update(kw)
    return R.StepQuantities(**base)


def group(cfg: R.RewardConfig, name: str, s: R.StepQuantities) -> np.ndarray:
    return sum(R.group_terms(getattr(cfg, name), s).values())


def terms(cfg: R.RewardConfig, name: str, s: R.StepQuantities) -> dict[str, np.ndarray]:
    return R.group_terms(getattr(cfg, name), s)


def test_rbf_matches_eq7():
    """RBF(x, y, s2) = exp(-|x - y|^2 / s2)."""
    assert R.rbf(np.array([1.0, 2.0]), np.array([0.0, 0.0]), 2.5) == pytest.approx(math.exp(-5 / 2.5))


def test_paper_preset_is_table_3():
    """The paper preset names exactly Table 3's terms with its coefficients."""
    assert PAPER.imitation == {"joint_pos": 1.0}
    assert PAPER.performance == {"lin_vel": 0.75, "ang_vel": 0.25}
    assert PAPER.regularization == {"torque": -1e-6, "joint_acc": -2e-8, "lin_vel_z": -2e-2, "ang_vel_xy": -2e-2,
                                    "action_rate": -1e-4}
    assert PAPER.other == {"fell": -50.0}


@pytest.mark.parametrize("cfg", [R.paper_rewards(), R.default_rewards()], ids=["paper", "default"])
def test_perfect_imitation_and_tracking_reach_r_star(cfg):
    """r^I and r^P both reach R* = 1 dt when the reference and the command are met exactly."""
    s = quantities(v_base=np.tile([0.4, 0.0, 0.0], (2, 1)))
    np.testing.assert_allclose(group(cfg, "imitation", s), R.r_star(DT))
    np.testing.assert_allclose(group(cfg, "performance", s), R.r_star(DT))


def test_imitation_uses_sigma2_of_one_and_a_half():
    """An offset of 0.5 rad on each of 12 joints gives 1 dt exp(-3 / 1.5)."""
    s = quantities(q=np.full((2, 12), 0.5))
    np.testing.assert_allclose(group(PAPER, "imitation", s), DT * math.exp(-3.0 / 1.5))


def test_velocity_tracking_coefficients():
    """Standing still against a 0.4 m/s command: 0.75 dt exp(-0.16/0.16) + 0.25 dt (yaw met)."""
    t = terms(PAPER, "performance", quantities())
    np.testing.assert_allclose(t["lin_vel"], 0.75 * DT * math.exp(-1.0))
    np.testing.assert_allclose(t["ang_vel"], 0.25 * DT)
    t = terms(PAPER, "performance", quantities(w_base=np.tile([0.0, 0.0, 1.0], (2, 1))))
    np.testing.assert_allclose(t["ang_vel"], 0.25 * DT * math.exp(-1.0 / 2.5))


def test_regularisation_terms_have_table3_coefficients():
    """Each penalty equals its coefficient x dt x the squared quantity."""
    s = quantities(torque=np.full((2, 20), 2.0), qdd=np.full((2, 20), 10.0), v_base=np.tile([0.0, 0.0, 0.5], (2, 1)),
                   w_base=np.tile([1.0, 2.0, 0.0], (2, 1)), action=np.ones((2, 20)))
    t = terms(PAPER, "regularization", s)
    np.testing.assert_allclose(t["torque"], -1e-6 * DT * 20 * 4.0)
    np.testing.assert_allclose(t["joint_acc"], -2e-8 * DT * 20 * 100.0)
    np.testing.assert_allclose(t["lin_vel_z"], -2e-2 * DT * 0.25)
    np.testing.assert_allclose(t["ang_vel_xy"], -2e-2 * DT * 5.0)
    np.testing.assert_allclose(t["action_rate"], -1e-4 * DT * 20.0)
    assert all(np.all(v <= 0) for v in t.values())


def test_alive_is_minus_fifty_below_the_fall_height_only():
    """-50 (not multiplied by dt) when h < 0.33 m, else 0."""
    t = terms(PAPER, "other", quantities(height=np.array([0.329, 0.331])))
    np.testing.assert_array_equal(t["fell"], [-50.0, 0.0])


def test_imitation_and_performance_stay_within_zero_and_r_star():
    """Eq. 4: 0 <= r^I, r^P <= R* for any state, for both presets."""
    rng = np.random.default_rng(0)
    for cfg in (R.paper_rewards(), R.default_rewards()):
        for _ in range(20):
            s = quantities(q=rng.normal(size=(2, 12)), v_base=rng.normal(size=(2, 3)), w_base=rng.normal(size=(2, 3)),
                           foot_z=rng.uniform(0, 0.05, (2, 2)), contact=rng.random((2, 2)) < 0.5)
            for name in ("imitation", "performance"):
                r = group(cfg, name, s)
                assert np.all(r >= 0) and np.all(r <= R.r_star(DT) + 1e-15)


def test_rhythm_terms_reward_the_reference_feet():
    """foot_height falls off with the height error (exp(-1) at 2 cm); contact counts matching feet."""
    s = quantities(foot_z=np.array([[0.02, 0.0], [0.0, 0.0]]), contact=np.array([[True, False], [False, False]]))
    np.testing.assert_allclose(R.foot_height(s), [math.exp(-1.0), 1.0])
    np.testing.assert_allclose(R.contact(s), [0.5, 0.0])


@pytest.mark.parametrize("bad", [
    {"imitation": {"joint_pos": 1.0, "foot_height": 0.5}},  # r^I could exceed R*
    {"imitation": {"torque": 1.0}},  # unbounded term in r^I
    {"performance": {"lin_vel": -0.5}},
    {"other": {"jump": 1.0}},
    {"regularization": {"torque": float("nan")}},
    {"imitation": {}},
])
def test_reward_configs_that_break_eq4_or_name_unknown_terms_are_refused(bad):
    """Unknown terms, non-finite scales, and r^I / r^P that could leave [0, R*] are config errors."""
    with pytest.raises(ConfigError):
        R.RewardConfig(**bad)


def test_reward_config_round_trips_through_a_dict():
    """to_dict / from_dict keep every scale; unknown groups are refused."""
    cfg = R.default_rewards()
    assert R.RewardConfig.from_dict(cfg.to_dict()) == cfg
    with pytest.raises(ConfigError):
        R.RewardConfig.from_dict({"bonus": {}})


def test_fine_tracking_terms_are_sharper_twins_of_table3():
    """lin_vel_fine / ang_vel_fine are the same RBFs with sigma^2 0.02 and 0.1; both pay 1 on target."""
    s = quantities(v_base=np.tile([0.32, 0.0, 0.0], (2, 1)), w_base=np.tile([0.0, 0.0, 0.15], (2, 1)))
    np.testing.assert_allclose(R.lin_vel_fine(s), math.exp(-0.08**2 / 0.02))
    np.testing.assert_allclose(R.ang_vel_fine(s), math.exp(-0.15**2 / 0.1))
    assert np.all(R.lin_vel_fine(s) < R.lin_vel(s)) and np.all(R.ang_vel_fine(s) < R.ang_vel(s))
    on = quantities(v_base=np.tile([0.4, 0.0, 0.0], (2, 1)))
    np.testing.assert_allclose(R.lin_vel_fine(on), 1.0)
    np.testing.assert_allclose(R.ang_vel_fine(on), 1.0)


def test_coarse_velocity_term_still_pays_far_from_the_target():
    """lin_vel_coarse is the planar-velocity RBF with sigma^2 1.0: 1 m/s off it pays exp(-1) where Table 3's
    term pays exp(-6.25); it is never below Table 3's and pays 1 on target."""
    far = quantities(v_base=np.tile([-0.6, 0.0, 0.0], (2, 1)))  # the command is +0.4 m/s
    np.testing.assert_allclose(R.lin_vel_coarse(far), math.exp(-1.0))
    np.testing.assert_allclose(R.lin_vel(far), math.exp(-1.0 / 0.16))
    near = quantities(v_base=np.tile([0.32, 0.05, 0.0], (2, 1)))
    assert np.all(R.lin_vel_coarse(near) > R.lin_vel(near))
    np.testing.assert_allclose(R.lin_vel_coarse(quantities(v_base=np.tile([0.4, 0.0, 0.0], (2, 1)))), 1.0)
    assert "lin_vel_coarse" in R.BOUNDED_TERMS


@pytest.mark.parametrize("base", [R.paper_rewards(), R.default_rewards()], ids=["paper", "default"])
def test_with_fine_tracking_splits_each_velocity_scale_and_keeps_r_star(base):
    """Half of lin_vel / ang_vel moves to the fine twin; the group still reaches R* exactly on target."""
    cfg = R.with_fine_tracking(base)
    for broad in ("lin_vel", "ang_vel"):
        assert cfg.performance[broad] == cfg.performance[f"{broad}_fine"] == base.performance[broad] / 2
    assert (cfg.imitation, cfg.regularization, cfg.other) == (base.imitation, base.regularization, base.other)
    s = quantities(v_base=np.tile([0.4, 0.0, 0.0], (2, 1)))
    np.testing.assert_allclose(group(cfg, "performance", s), R.r_star(DT))
    off = quantities(v_base=np.tile([0.3, 0.0, 0.0], (2, 1)))
    assert np.all(group(cfg, "performance", off) < group(base, "performance", off))


def test_feet_slip_sums_the_soles_floor_speeds():
    """feet_slip adds both soles' speeds [m/s]; a sole in the air (speed 0 by the env's rule) adds nothing."""
    s = quantities(foot_slip=np.array([[0.1, 0.05], [0.0, 0.0]]))
    np.testing.assert_allclose(R.feet_slip(s), [0.15, 0.0])
    cfg = R.RewardConfig(regularization={"feet_slip": -1.0})
    np.testing.assert_allclose(group(cfg, "regularization", s), [-0.15 * DT, 0.0])


def test_feet_twist_sums_the_soles_floor_yaw_rates():
    """feet_twist adds both soles' yaw-rate magnitudes [rad/s], per second of the step (scale * value * dt)."""
    s = quantities(foot_twist=np.array([[0.2, 0.1], [0.0, 0.0]]))
    np.testing.assert_allclose(R.feet_twist(s), [0.3, 0.0])
    cfg = R.RewardConfig(regularization={"feet_twist": -0.5})
    np.testing.assert_allclose(group(cfg, "regularization", s), [-0.15 * DT, 0.0])


def test_legs_touch_costs_its_scale_per_second_of_the_legs_touching():
    """legs_touch is 1 while the legs touch, 0 apart, per second of the step (scale * value * dt)."""
    s = quantities(legs_touching=np.array([True, False]))
    np.testing.assert_array_equal(R.legs_touch(s), [1.0, 0.0])
    cfg = R.RewardConfig(regularization={"legs_touch": -2.0})
    np.testing.assert_allclose(group(cfg, "regularization", s), [-2.0 * DT, 0.0])


def test_hops_count_each_hopping_touch_down_once_not_per_second():
    """An event term: a foot put down after a hop costs its scale (no dt), two at once twice."""
    s = quantities(hops=np.array([[True, True], [False, False]]))
    np.testing.assert_array_equal(R.hops(s), [2.0, 0.0])
    cfg = R.RewardConfig(regularization={"hops": -0.5})
    np.testing.assert_allclose(group(cfg, "regularization", s), [-1.0, 0.0])


def test_a_sway_that_averages_out_costs_the_cycle_terms_nothing_where_a_drift_costs_them_much():
    """Over one cycle a sideways sway of +-0.2 m/s averages to zero; a constant 0.05 m/s drift (the criterion's
    tolerance) costs the cycle term exp(-1/2), Table 3's instantaneous kernel only 1.6 %."""
    swaying = quantities(v_base=np.array([[0.4, 0.2, 0.0], [0.4, -0.2, 0.0]]),
                         velocity_cycle_mean=np.array([[0.4, 0.0, 0.0], [0.4, 0.0, 0.0]]))
    np.testing.assert_allclose(R.lin_vel_cycle(swaying), 1.0)
    assert np.all(R.lin_vel(swaying) < 0.8)
    drift = quantities(v_base=np.array([[0.4, 0.05, 0.0]] * 2), w_base=np.array([[0.0, 0.0, 0.1]] * 2),
                       velocity_cycle_mean=np.array([[0.4, 0.05, 0.1]] * 2))
    np.testing.assert_allclose(R.lin_vel_cycle(drift), math.exp(-0.5))
    np.testing.assert_allclose(R.ang_vel_cycle(drift), math.exp(-0.5))
    assert R.lin_vel(drift)[0] == pytest.approx(math.exp(-0.0025 / 0.16))
    # both are bounded in [0, 1], so the performance group may use them (Eq. 4)
    cfg = R.RewardConfig(performance={"lin_vel": 0.375, "lin_vel_cycle": 0.375, "ang_vel": 0.125,
                                    "ang_vel_cycle": 0.125})
    assert sum(R.group_terms(cfg.performance, swaying).values())[0] <= R.r_star(0.02) + 1e-12


def test_a_ramp_moves_its_term_linearly_between_its_sample_counts_and_only_it():
    """Up to the ramp's start the group's scale, from its end the final one, linear between; the other scales and
    groups stay, and the config at any sample count has no ramp left."""
    cfg = R.default_rewards().with_groups({"ramp": {"other.fell": [-10.0, 100, 300]}})
    assert R.RewardConfig(other={"fell": -50.0}, ramp={"other.fell": (-10.0, 100, 300)}).ramp == cfg.ramp
    for samples, want in ((0, -50.0), (100, -50.0), (200, -30.0), (250, -20.0), (300, -10.0), (10**9, -10.0)):
        at = cfg.at_samples(samples)
        assert at.other["fell"] == pytest.approx(want) and at.scale("other.fell") == at.other["fell"]
        assert at.other["contact"] == cfg.other["contact"] and at.regularization == cfg.regularization
        assert at.imitation == cfg.imitation and at.performance == cfg.performance and at.ramp == {}
    assert cfg.other["fell"] == -50.0  # the config itself is not moved


def test_a_ramped_config_round_trips_and_a_plain_one_writes_no_ramp():
    cfg = R.default_rewards().with_groups({"ramp": {"other.fell": [-10.0, 0, 5], "regularization.torque": [0, 1, 2]}})
    d = cfg.to_dict()
    assert d["ramp"] == {"other.fell": [-10.0, 0, 5], "regularization.torque": [0.0, 1, 2]}
    assert R.RewardConfig.from_dict(d) == cfg
    assert "ramp" not in R.default_rewards().to_dict()


@pytest.mark.parametrize("ramp, match", [
    ({"performance.lin_vel": [0.5, 0, 10]}, "regularization\\] or \\[other\\]"),  # r^P stays fixed (Eq. 4)
    ({"imitation.joint_pos": [0.0, 0, 10]}, "group.term"),
    ({"other.hops": [-1.0, 0, 10]}, "group.term"),  # not a term of [other] here
    ({"fell": [-1.0, 0, 10]}, "group.term"),
    ({"other.fell": [-1.0, 10, 10]}, "start < end"),
    ({"other.fell": [-1.0, -1, 10]}, "start < end"),
    ({"other.fell": [float("inf"), 0, 10]}, "finite"),
    ({"other.fell": [True, 0, 10]}, "finite"),
    ({"other.fell": [-1.0, 0.5, 10]}, "sample"),
    ({"other.fell": [-1.0, 10]}, "final scale, start, end"),
    ({"other.fell": -1.0}, "final scale, start, end"),
])
def test_bad_ramps_are_refused_with_what_they_must_be(ramp, match):
    with pytest.raises(ConfigError, match=match):
        R.default_rewards().with_groups({"ramp": ramp})
