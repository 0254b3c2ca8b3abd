"""The imitated rhythm (rl.env.cadence): a reference quickened for a faster target, same steps, and the
walking criterion still measured against the reference as given."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from conftest import mos_gait

from gaitref.authoring.reference import retimed
from gaitref.errors import ConfigError
from rl.config import EnvConfig, TrainConfig
from rl.env.cadence import MAX_CADENCE_RATIO, cadence_ratio, reference_for_target, retimed_step_period
from rl.presets import TrainOptions, build_config, preset_config

REF_04 = mos_gait(vx=0.4)


@pytest.mark.parametrize(("target", "expected"), [
    ((0.6, 0.0, 0.0), math.sqrt(1.5)),  # task 1.2
    ((0.4, 0.0, 0.0), 1.0),  # the reference's own speed
    ((0.3, 0.0, 0.0), 1.0),  # slower: never slowed down
    ((-0.6, 0.0, 0.0), 1.0),  # the other way (task 2.3's kind)
    ((0.0, 0.6, 0.0), 1.0),  # sideways: nothing along the reference's direction
    ((0.4, 0.0, -1.0), 1.0),  # a turn at the same speed
    ((2.0, 0.0, 0.0), MAX_CADENCE_RATIO),  # clipped
])
def test_cadence_ratio_quickens_only_for_a_faster_target_along_the_reference(target, expected):
    assert cadence_ratio(REF_04, target) == pytest.approx(expected)


def test_cadence_ratio_of_a_standing_reference_is_one():
    assert cadence_ratio(mos_gait(vx=0.0), (0.6, 0.0, 0.0)) == 1.0


def test_task_2_2_is_clipped_and_task_1_2_gets_a_quarter_more_steps():
    assert cadence_ratio(mos_gait(vx=0.15), (0.6, 0.0, 0.0)) == MAX_CADENCE_RATIO
    # 0.3 s / sqrt(1.5) = 0.245 s, nearest sampled period 0.24 s
    assert retimed_step_period(REF_04, cadence_ratio(REF_04, (0.6, 0, 0))) == pytest.approx(0.24)


@pytest.mark.parametrize("ratio", [1.0, 1.03, 1.1, 1.2, MAX_CADENCE_RATIO])
def test_retimed_step_period_samples_exactly_and_is_never_longer(ratio):
    p = retimed_step_period(REF_04, ratio)
    assert p <= REF_04.step_period + 1e-12
    steps = p / (REF_04.dt / 2)
    assert abs(steps - round(steps)) < 1e-9
    mos_gait(vx=0.4, step_period=p)  # a valid gait


def test_retimed_reference_keeps_the_steps_and_quickens_the_rhythm(mos, mos_ref_04):
    fast = retimed(mos, mos_ref_04, 0.24)
    g0, g1 = mos_ref_04.gait, fast.gait
    assert g1.step_period == pytest.approx(0.24)
    assert g1.vx == pytest.approx(0.5)  # 0.4 m/s x 0.30 / 0.24
    assert g1.vx * g1.step_period == pytest.approx(g0.vx * g0.step_period)  # same step length
    assert (g1.swing_height, g1.double_support, g1.body_height, g1.cycles) == \
           (g0.swing_height, g0.double_support, g0.body_height, g0.cycles)
    assert fast.meta["frames_per_cycle"] == 24 and mos_ref_04.meta["frames_per_cycle"] == 30
    assert fast.meta["content_hash"] != mos_ref_04.meta["content_hash"]
    # the same swing apex and joint excursions, faster
    assert fast.foot_pos[:, :, 2].max() == pytest.approx(mos_ref_04.foot_pos[:, :, 2].max(), abs=1e-3)
    s0, s1 = (r.meta["steady_cycle"] for r in (mos_ref_04, fast))
    span0 = np.ptp(mos_ref_04.joint_pos[s0[0]:s0[1]], axis=0)
    span1 = np.ptp(fast.joint_pos[s1[0]:s1[1]], axis=0)
    assert np.allclose(span0, span1, atol=0.02)
    assert np.abs(fast.joint_vel).max() > 1.1 * np.abs(mos_ref_04.joint_vel).max()


def test_reference_for_target_returns_the_given_reference_when_nothing_changes(mos, mos_ref_04):
    assert reference_for_target(mos, mos_ref_04, (0.6, 0, 0), "reference") is mos_ref_04
    assert reference_for_target(mos, mos_ref_04, (0.4, 0, 0), "target") is mos_ref_04
    assert reference_for_target(mos, mos_ref_04, (0.6, 0, 0), "target").gait.step_period == pytest.approx(0.24)
    with pytest.raises(ValueError, match="cadence"):
        reference_for_target(mos, mos_ref_04, (0.6, 0, 0), "fast")


def test_every_preset_trains_on_the_reference_as_given_and_retime_is_a_checked_saved_option():
    with pytest.raises(ConfigError, match="cadence must be one of"):
        EnvConfig(cadence="fast")
    for name in ("default", "robust", "paper"):
        assert preset_config(name).env.cadence == "reference"
    retimed_cfg = build_config("default", TrainOptions(cadence="target"))
    assert TrainConfig.from_dict(retimed_cfg.to_dict()).env.cadence == "target"
    old = retimed_cfg.to_dict()
    del old["env"]["cadence"]  # a run saved before the setting existed evaluates as it was trained
    assert TrainConfig.from_dict(old).env.cadence == "reference"


def test_env_imitates_the_quickened_cycle_but_judges_against_the_given_reference(mos, mos_ref_04):
    from rl.env.mimic import MimicEnv

    cfg = replace(preset_config("default").env, cadence="target")
    fast = MimicEnv(mos, mos_ref_04, replace(cfg, num_envs=2, target=(0.6, 0.0, 0.0)))
    same = MimicEnv(mos, mos_ref_04, replace(cfg, num_envs=2, target=(0.4, 0.0, 0.0)))
    given = MimicEnv(mos, mos_ref_04, replace(preset_config("default").env, num_envs=2, target=(0.6, 0.0, 0.0)))
    assert fast.fpc == 24 and same.fpc == 30 and given.fpc == 30
    assert given.ref is mos_ref_04
    assert fast.imitated_step_period_s == pytest.approx(0.24)
    assert fast.step_period_s == pytest.approx(0.3) == same.step_period_s  # the criterion's rhythm
    # the reference states and the cycle come from the quickened reference: faster base velocity
    assert fast._init_qvel[:, 0].mean() == pytest.approx(0.5, abs=0.05)
    assert same._init_qvel[:, 0].mean() == pytest.approx(0.4, abs=0.05)
    obs = fast.get_observations()
    assert np.isfinite(obs["policy"].numpy()).all()


def test_policy_json_records_the_imitated_reference_besides_the_given_one(mos, mos_ref_04):
    from rl.env.mimic import MimicEnv
    from rl.runs.export import policy_metadata

    for cadence, same in (("reference", True), ("target", False)):
        cfg = build_config("default", TrainOptions(target=(0.6, 0.0, 0.0), num_envs=2))
        cfg = replace(cfg, env=replace(cfg.env, cadence=cadence))
        env = MimicEnv(mos, mos_ref_04, cfg.env)
        meta = policy_metadata(mos, mos_ref_04, env, cfg)
        assert meta["reference_hash"] == mos_ref_04.meta["content_hash"]
        assert (meta["imitated_reference_hash"] == meta["reference_hash"]) is same
        assert meta["imitated_reference_hash"] == env.ref.meta["content_hash"]


def test_cli_retime_is_a_flag_and_a_bad_value_is_one_line(cli, mos_ref_04, tmp_path):
    from gaitref.authoring import reference

    ref = reference.save(mos_ref_04, tmp_path / "ref.npz")
    code, _out, err = cli(["train", ref, "--target", "0.6,0,0", "--retime=fast", "--out", tmp_path / "run"])
    assert code == 2 and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "run").exists()
