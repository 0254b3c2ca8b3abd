"""The adaptive anchor (issue 26): Eq. 6 moves the residual's anchor from the reference to the nominal posture."""

from __future__ import annotations

import csv
import json
from dataclasses import replace

import numpy as np
import pytest

from gaitref.authoring import reference
from gaitref.authoring.gait import GaitParams
from gaitref.errors import ConfigError
from rl.config import EnvConfig, PPOConfig, TrainConfig
from rl.env.anchor import AnchorFade
from rl.env.mimic import MimicEnv


@pytest.fixture(scope="module")
def ref(mos):
    return reference.make_reference(mos, GaitParams.for_robot(mos.spec.gait_defaults, vx=0.4, cycles=3))


def test_the_share_moves_by_the_samples_and_the_balance_of_eq6_and_stays_in_zero_one():
    fade = AnchorFade(samples=1000.0)
    assert fade.advance(1.0, encouraged=0.0, discouraged=1.0, samples=250) == pytest.approx(0.75)
    assert fade.advance(0.5, encouraged=0.3, discouraged=0.1, samples=500) == pytest.approx(0.6)
    assert fade.advance(0.5, encouraged=0.2, discouraged=0.2, samples=500) == pytest.approx(0.5)
    assert fade.advance(0.1, encouraged=0.0, discouraged=1.0, samples=500) == 0.0
    assert fade.advance(0.9, encouraged=1.0, discouraged=0.0, samples=500) == 1.0


def test_a_zero_action_targets_the_nominal_posture_plus_the_share_of_the_way_to_the_reference(mos, ref):
    env = MimicEnv(mos, ref, EnvConfig(num_envs=3, threads=1, action_offset="adaptive"), seed=0)
    frames = MimicEnv(mos, ref, EnvConfig(num_envs=3, threads=1, action_offset="reference"), seed=0)
    q_ref = frames.action_offset()
    np.testing.assert_allclose(env.action_offset(), q_ref)  # the share starts at 1: the residual of the default
    env.anchor_share = 0.0
    np.testing.assert_allclose(env.action_offset(), np.broadcast_to(mos.q_nominal, q_ref.shape))
    env.anchor_share = 0.25
    np.testing.assert_allclose(env.action_offset(), mos.q_nominal + 0.25 * (q_ref - mos.q_nominal))


@pytest.mark.parametrize("bad, match", [
    (dict(anchor_share=1.5), "anchor_share"), (dict(anchor_fade_samples=0.0), "anchor_fade_samples"),
    (dict(action_offset="adaptive", commands=((0.0, 0.4), (0.0, 0.0), (0.0, 0.0)), target=(0.2, 0.0, 0.0)),
     "one reference"),
])
def test_bad_anchor_settings_are_refused(bad, match):
    with pytest.raises(ConfigError, match=match):
        EnvConfig(**bad)


def test_training_moves_the_anchor_records_it_and_a_controller_uses_the_trained_share(tmp_path, mos, ref,
                                                                                      monkeypatch):
    """Each iteration moves the share by its samples over the fade's times (encouraged - discouraged), as its
    progress row says; the evaluation and the exported policy use the newest share; a loaded run's config holds
    it; the ONNX controller's zero action is the training environment's; a resume goes on from it."""
    import rl.training.loop as T
    from gaitref.deploy import controller, policy_file
    from rl.runs.folder import load_run_config

    seen = []
    real_eval = T.evaluate_walking

    def spy(env, policy, seconds, **kw):
        seen.append(env.anchor_share)
        return real_eval(env, policy, seconds, **kw)

    samples = 8 * 4
    cfg = TrainConfig(env=EnvConfig(num_envs=8, threads=1, action_offset="adaptive", anchor_fade_samples=4 * samples),
                      iterations=3, save_interval=1, eval_interval=1, eval_envs=2, eval_seconds=0.2,
                      ppo=PPOConfig(num_steps_per_env=4, actor_hidden=(8,), critic_hidden=(8,)))
    run = tmp_path / "run"
    monkeypatch.setattr(T, "evaluate_walking", spy)
    T.train(mos, ref, cfg, run)
    monkeypatch.setattr(T, "evaluate_walking", real_eval)
    rows = list(csv.DictReader((run / "progress.csv").open()))
    share = 1.0
    for row in rows:
        share = min(1.0, max(0.0, share + (float(row["imitation_encouraged"]) - float(row["imitation_discouraged"]))
                             / 4))
        assert float(row["anchor_share"]) == pytest.approx(share)
    assert seen == pytest.approx([float(r["anchor_share"]) for r in rows])
    meta = json.loads((run / "policy.json").read_text())
    assert meta["action_offset"] == "adaptive" and meta["anchor_share"] == pytest.approx(share)
    loaded = TrainConfig.from_dict(load_run_config(run)["train"])
    assert loaded.env.anchor_share == pytest.approx(share)
    info = policy_file.read_policy_info(run / "policy.json")
    ctrl = controller.PolicyController(run / "policy.onnx", info)
    env = MimicEnv(mos, ref, replace(loaded.env, num_envs=1), seed=0)
    env.reset_envs(np.array([0]), phases=np.array([5]))
    ctrl.frame = 5
    np.testing.assert_allclose(ctrl.offset(), env.action_offset()[0], atol=1e-9)
    T.train(mos, ref, replace(cfg, iterations=1), run, resume=True)
    rows = list(csv.DictReader((run / "progress.csv").open()))
    last = rows[-1]
    expected = min(1.0, max(0.0, share + (float(last["imitation_encouraged"]) - float(last["imitation_discouraged"]))
                            / 4))
    assert float(last["anchor_share"]) == pytest.approx(expected)


@pytest.mark.parametrize("share", [1.5, -0.1, "half", None])
def test_a_policy_file_with_a_bad_anchor_share_is_refused_in_one_line(tmp_path, tiny_run, share):
    from gaitref.deploy import policy_file
    from gaitref.errors import PlayerError

    meta = json.loads((tiny_run.path / "policy.json").read_text())
    meta.update(action_offset="adaptive", anchor_share=share)
    bad = tmp_path / "policy.json"
    bad.write_text(json.dumps(meta))
    with pytest.raises(PlayerError, match="anchor_share"):
        policy_file.read_policy_info(bad)
    meta["anchor_share"] = 0.25
    bad.write_text(json.dumps(meta))
    assert policy_file.read_policy_info(bad).anchor_share == 0.25
