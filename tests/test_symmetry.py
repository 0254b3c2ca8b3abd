"""Left/right mirror for rsl-rl's symmetry augmentation: the mirror of a state's observation is the
observation of the mirrored state."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import torch

from gaitref.authoring import reference
from gaitref.authoring.gait import GaitParams
from rl.env.mimic import MimicEnv
from rl.env.symmetry import Mirror, joint_mirror, mirror_batch, mirror_gap
from rl.presets import default_config


@pytest.fixture(scope="module")
def env(mos):
    ref = reference.make_reference(mos, GaitParams.for_robot(mos.spec.gait_defaults, vx=0.4, cycles=3))
    return MimicEnv(mos, ref, replace(default_config().env, num_envs=2, threads=1), seed=3)


def test_joint_signs_come_from_the_axes(mos):
    perm, sign = joint_mirror(mos)
    name = dict(zip(mos.joint_names, range(mos.nj), strict=True))
    for j in ("left_hip_roll", "left_ankle_roll", "left_knee_yaw", "head_yaw"):
        assert sign[name[j]] == -1.0, j
    for j in ("left_hip_pitch", "left_knee_pitch", "head_pitch"):
        assert sign[name[j]] == 1.0, j
    assert mos.joint_names[perm[name["left_knee_pitch"]]] == "right_knee_pitch"
    assert np.all(perm[perm] == np.arange(mos.nj))


@pytest.mark.parametrize("left, right", [("left_hip", "right_hip"), ("LeftHip", "RightHip"),
                                         ("LEFT_HIP_X", "RIGHT_HIP_X"), ("l_hip", "r_hip"), ("LHipPitch", "RHipPitch")])
def test_left_and_right_joints_pair_in_the_usual_spellings(left, right):
    """Alexander's URDF spells its joints LEFT_HIP_X / RIGHT_HIP_X (the mirror refused them before)."""
    from rl.env.symmetry import _partner

    names = {left, right, "waist"}
    assert _partner(left, names) == right and _partner(right, names) == left
    assert _partner("waist", names) == "waist"


def test_the_steady_cycle_mirrors_onto_itself_half_a_cycle_later(mos, env):
    perm, sign = joint_mirror(mos)
    q, h = env.cycle_q, env.fpc // 2
    for i in range(env.fpc):
        np.testing.assert_allclose(q[(i + h) % env.fpc], sign * q[i][perm], atol=1e-9)


def test_the_mirror_of_an_observation_is_the_observation_of_the_mirrored_state(mos, env):
    rng = np.random.default_rng(0)
    for _ in range(9):
        env.step(torch.from_numpy(rng.normal(0, 0.3, (2, mos.nj)).astype(np.float32)))
    perm, sign = joint_mirror(mos)
    idx = env.index
    qpos, qvel = env._qpos[0].copy(), env._qvel[0].copy()
    m_qpos, m_qvel = qpos.copy(), qvel.copy()
    m_qpos[1] = -qpos[1]
    w, x, y, z = qpos[3:7]
    m_qpos[3:7] = [w, -x, y, -z]  # S R S for the reflection S = diag(1, -1, 1)
    m_qpos[idx.qpos] = sign * qpos[idx.qpos][perm]
    m_qvel[0:3] = qvel[0:3] * [1, -1, 1]
    m_qvel[3:6] = qvel[3:6] * [-1, 1, -1]
    m_qvel[idx.dof] = sign * qvel[idx.dof][perm]
    env._qpos[1], env._qvel[1] = m_qpos, m_qvel
    env.phase0[1] = env.phase0[0] + env.fpc // 2
    env.ep_len[1] = env.ep_len[0]
    env.last_action[1] = sign * env.last_action[0][perm]
    obs = env._observe()
    mirrored = Mirror(env).observations(obs)
    for group in ("policy", "critic"):
        np.testing.assert_allclose(mirrored[group][0].numpy(), obs[group][1].numpy(), atol=1e-5)


def test_the_augmentation_doubles_the_batch_and_is_an_involution(env):
    obs = env.get_observations()
    a = torch.randn(2, env.num_actions)
    o2, a2 = mirror_batch(env, obs, a)
    assert o2.batch_size[0] == 4 and a2.shape == (4, env.num_actions)
    m = Mirror(env)
    np.testing.assert_allclose(m.actions(m.actions(a)).numpy(), a.numpy())
    np.testing.assert_allclose(o2["policy"][:2].numpy(), obs["policy"].numpy())


def test_training_with_symmetry_mirrors_every_ppo_mini_batch(mos, env, tmp_path, monkeypatch):
    """With ``symmetry`` on, rsl-rl's PPO update calls :func:`mirror_batch` on each mini-batch and learns from
    twice the samples; with it off, never."""
    import rl.env.symmetry
    from rl.training.loop import train

    sizes = []

    def counting(env, obs, actions):  # noqa: ANN001, ANN202
        o, a = mirror_batch(env, obs, actions)
        sizes.append((None if obs is None else obs.batch_size[0], None if o is None else o.batch_size[0]))
        return o, a

    monkeypatch.setattr(rl.env.symmetry, "mirror_batch", counting)
    cfg = default_config()
    cfg = replace(cfg, env=replace(cfg.env, num_envs=8, threads=1),
                  ppo=replace(cfg.ppo, num_steps_per_env=4, symmetry=True), iterations=2, eval_envs=2,
                  eval_seconds=0.2)
    train(mos, env.ref, cfg, tmp_path / "run")
    batches = [(n, m) for n, m in sizes if n is not None]
    per_update = cfg.ppo.num_learning_epochs * cfg.ppo.num_mini_batches
    assert len(batches) >= 2 * per_update  # both iterations' updates, every mini-batch
    assert all(m == 2 * n for n, m in batches)
    sizes.clear()
    train(mos, env.ref, replace(cfg, ppo=replace(cfg.ppo, symmetry=False)), tmp_path / "plain")
    assert sizes == []


def test_the_mirror_loss_pulls_the_actor_toward_its_mirror_without_doubling_the_batch(mos, env, tmp_path,
                                                                                        monkeypatch):
    """``mirror_loss`` > 0: rsl-rl mirrors only the observations of each mini-batch (no doubled PPO batch), the
    actor's mirror MSE is logged in progress.csv, and with a large coefficient it falls well below the same
    run's without the loss (which logs no such column)."""
    import csv

    import rl.env.symmetry
    from rl.training.loop import train

    calls = []

    def counting(env, obs, actions):  # noqa: ANN001, ANN202
        calls.append((obs is not None, actions is not None))
        return mirror_batch(env, obs, actions)

    monkeypatch.setattr(rl.env.symmetry, "mirror_batch", counting)
    cfg = default_config()
    cfg = replace(cfg, env=replace(cfg.env, num_envs=8, threads=1),
                  ppo=replace(cfg.ppo, num_steps_per_env=8, mirror_loss=50.0), iterations=6, eval_envs=2,
                  eval_seconds=0.2)
    assert cfg.rsl_rl_dict()["algorithm"]["symmetry_cfg"]["use_data_augmentation"] is False
    train(mos, env.ref, cfg, tmp_path / "run")
    assert calls and (True, True) not in calls  # observations alone, then actions alone: no augmented batch
    rows = list(csv.DictReader(open(tmp_path / "run" / "progress.csv")))
    mse = [float(r["mirror_loss"]) for r in rows]
    assert mse[-1] < 0.5 * mse[0]
    calls.clear()
    train(mos, env.ref, replace(cfg, ppo=replace(cfg.ppo, mirror_loss=0.0)), tmp_path / "plain")
    assert calls == []
    assert "mirror_loss" not in next(csv.DictReader(open(tmp_path / "plain" / "progress.csv")))


def test_a_negative_mirror_loss_is_refused():
    from gaitref.errors import ConfigError
    from rl.config import PPOConfig

    with pytest.raises(ConfigError, match="mirror-loss"):
        PPOConfig(mirror_loss=-1.0)


def test_the_mirror_gap_is_zero_for_a_mirror_symmetric_policy_and_not_otherwise(env):
    """A linear policy f and its symmetrised 1/2 (f(o) + M f(M o)): the gap of the second is 0, the first's is not,
    and it is per action."""
    m = Mirror(env)
    obs = env.get_observations()
    w = torch.from_numpy(np.random.default_rng(1).normal(0, 0.1, (obs["policy"].shape[1], env.num_actions))
                         .astype(np.float32))

    def f(o):  # noqa: ANN001, ANN202
        return o["policy"] @ w

    def symmetric(o):  # noqa: ANN001, ANN202
        return 0.5 * (f(o) + m.actions(f(m.observations(o))))

    gap = mirror_gap(f, m, obs)
    assert gap.shape == (env.num_actions,) and gap.mean() > 1e-4
    np.testing.assert_allclose(mirror_gap(symmetric, m, obs), 0.0, atol=1e-10)
