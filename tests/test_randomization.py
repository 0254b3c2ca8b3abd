"""Domain randomisation: values in range, per environment, deterministic under a seed, and really applied."""

from __future__ import annotations

import json
from dataclasses import replace

import mujoco
import numpy as np
import pytest
import torch

from gaitref.authoring import reference
from gaitref.authoring.gait import GaitParams
from gaitref.errors import ConfigError
from gaitref.simulation.scene import PhysicsConfig, build_model
from rl.config import EnvConfig, TrainConfig
from rl.env.mimic import MimicEnv
from rl.env.randomization import RandomizationConfig, robust_randomization
from rl.presets import preset_config


@pytest.fixture(scope="module")
def ref(mos):
    return reference.make_reference(mos, GaitParams.for_robot(mos.spec.gait_defaults, vx=0.4, cycles=3))


def make(mos, ref, rnd: RandomizationConfig, n=16, seed=0) -> MimicEnv:
    return MimicEnv(mos, ref, EnvConfig(num_envs=n, threads=1, randomization=rnd), seed=seed)


def record_servo_targets(env: MimicEnv) -> list[np.ndarray]:
    """Wrap the environment's batch so that every physics step appends the servo targets in force."""
    seen: list[np.ndarray] = []

    class Recording:
        def __init__(self, batch):
            self._batch = batch

        def step(self, nstep):
            for _ in range(nstep):
                seen.append(env._ctrl[:, env.index.actuator].copy())
                self._batch.step(nstep=1)

    env.batch = Recording(env.batch)
    return seen


RANGES = {k: v for k, v in robust_randomization().to_dict().items() if isinstance(v, list)}


def test_values_lie_in_their_ranges_and_differ_per_environment(mos, ref):
    env = make(mos, ref, robust_randomization(), n=32)
    values = env.randomizer.values
    assert set(RANGES) <= set(values)
    for name, (lo, hi) in RANGES.items():
        v = values[name]
        assert np.all(np.isfinite(v)) and v.min() >= lo and v.max() <= hi, name
        assert len(np.unique(v.reshape(len(v), -1)[:, 0])) == 32, f"{name}: one draw per environment"
    off = values["base_com_offset_m"]
    assert np.all(np.abs(off) <= 0.01) and len(np.unique(off[:, 0])) == 32


def test_the_draws_are_written_into_each_simulations_model(mos, ref):
    env = make(mos, ref, robust_randomization(), n=8)
    m, b, v, idx = env.model, env.batch, env.randomizer.values, env.index
    np.testing.assert_allclose(b.expanded("body_mass")[:, 1:], m.body_mass[1:] * v["link_mass_scale"])
    np.testing.assert_allclose(b.expanded("geom_friction")[:, idx.floor_geom, 0], v["floor_friction"])
    a = idx.actuator
    np.testing.assert_allclose(b.expanded("actuator_gainprm")[:, a, 0], m.actuator_gainprm[a, 0] * v["kp_scale"])
    np.testing.assert_allclose(b.expanded("actuator_biasprm")[:, a, 1], -b.expanded("actuator_gainprm")[:, a, 0])
    np.testing.assert_allclose(b.expanded("actuator_forcerange")[:, a, 1],
                               m.actuator_forcerange[a, 1] * v["motor_strength_scale"])
    # the stall torque and the back-EMF damping scale together: the no-load speed is the servo's
    np.testing.assert_allclose(b.expanded("actuator_forcerange")[:, a, 1] / b.expanded("dof_damping")[:, idx.dof],
                               np.broadcast_to(m.actuator_forcerange[a, 1] / m.dof_damping[idx.dof], (8, len(a))))
    np.testing.assert_allclose(b.expanded("body_ipos")[:, idx.base_body] - m.body_ipos[idx.base_body],
                               v["base_com_offset_m"])
    # set_const followed the masses: each simulation's total mass is its own
    np.testing.assert_allclose(b.expanded("body_subtreemass")[:, 1], b.expanded("body_mass")[:, 1:].sum(axis=1))


def test_same_seed_same_draws_other_seed_other_draws(mos, ref):
    a, b, c = (make(mos, ref, robust_randomization(), n=8, seed=s) for s in (3, 3, 4))
    for name in RANGES:
        np.testing.assert_array_equal(a.randomizer.values[name], b.randomizer.values[name])
        assert not np.array_equal(a.randomizer.values[name], c.randomizer.values[name])
    act = torch.zeros(8, mos.nj)
    for _ in range(30):
        oa, *_ = a.step(act)
        ob, *_ = b.step(act)
    np.testing.assert_array_equal(oa["policy"].numpy(), ob["policy"].numpy())


def test_a_reset_redraws_only_the_environments_it_resets(mos, ref):
    env = make(mos, ref, robust_randomization(), n=8)
    before = env.randomizer.values["kp_scale"].copy()
    env.reset_envs(np.array([2, 5]))
    after = env.randomizer.values["kp_scale"]
    keep = [0, 1, 3, 4, 6, 7]
    np.testing.assert_array_equal(before[keep], after[keep])
    assert not np.allclose(before[[2, 5]], after[[2, 5]])


def test_off_by_default_and_in_the_paper_and_default_presets(mos, ref):
    assert not RandomizationConfig().enabled
    assert not preset_config("paper").env.randomization.enabled
    assert not preset_config("default").env.randomization.enabled
    assert preset_config("robust").env.randomization == robust_randomization()
    env = make(mos, ref, RandomizationConfig(), n=4)
    assert env.randomizer.values == {}
    np.testing.assert_array_equal(env.batch.get_model(0).body_mass, env.model.body_mass)


def test_floor_friction_is_the_contacts_friction():
    """The floor has contact priority: a floor slipperier than the robot's geoms (friction 1) is slippery.
    (Without the priority MuJoCo takes the larger of the two, and a floor of 0.3 was a floor of 1.)"""
    from gaitref.robot import load_robot

    m = build_model(load_robot("mos"), PhysicsConfig(floor_friction=0.3))
    d = mujoco.MjData(m)
    d.qpos[2] = 0.3
    for _ in range(100):
        mujoco.mj_step(m, d)
    assert d.ncon > 0
    np.testing.assert_allclose(d.contact.friction[: d.ncon, 0], 0.3)


def test_latency_holds_the_previous_target_for_whole_physics_steps(mos, ref):
    """With 10 ms of latency (2 physics steps of 5 ms) the servo sees the previous target for the
    first two substeps of a control step, the new one for the last two."""
    rnd = RandomizationConfig(latency_s=(0.01, 0.01))
    env = make(mos, ref, rnd, n=3)
    assert np.all(env.randomizer.latency_steps == 2)
    seen = record_servo_targets(env)
    a1, a2 = torch.full((3, mos.nj), 0.4), torch.full((3, mos.nj), -0.4)
    env.step(a1)
    t1 = env._target_history[0].copy()
    env.step(a2)
    t2 = env._target_history[0].copy()
    assert not np.allclose(t1, t2)
    np.testing.assert_allclose(seen[4], t1)
    np.testing.assert_allclose(seen[5], t1)
    np.testing.assert_allclose(seen[6], t2)
    np.testing.assert_allclose(seen[7], t2)


def test_latency_beyond_one_control_period_reaches_back_further(mos, ref):
    env = make(mos, ref, RandomizationConfig(latency_s=(0.03, 0.03)), n=2)  # 6 physics steps
    assert env._target_history.shape[0] == 3
    seen = record_servo_targets(env)
    targets = []
    for v in (0.3, -0.3, 0.1):
        env.step(torch.full((2, mos.nj), v))
        targets.append(env._target_history[0].copy())
    # physics step 8 + s of the third control step: the target issued ceil((6 - s) / 4) steps before
    np.testing.assert_allclose(seen[8], targets[0])
    np.testing.assert_allclose(seen[9], targets[0])
    np.testing.assert_allclose(seen[10], targets[1])
    np.testing.assert_allclose(seen[11], targets[1])


def test_observation_noise_on_the_actor_only_and_within_its_amplitude(mos, ref):
    rnd = RandomizationConfig(obs_noise={"joint_vel": 0.5, "projected_gravity": 0.05})
    env = make(mos, ref, rnd, n=8)
    clean = make(mos, ref, RandomizationConfig(), n=8)
    obs = env.get_observations()
    lay = dict(env.layout.actor)
    start = {}
    col = 0
    for name, size in env.layout.actor:
        start[name] = slice(col, col + size)
        col += size
    actor, critic = obs["policy"].numpy(), obs["critic"].numpy()
    diff = actor - critic[:, : actor.shape[1]]
    assert np.all(np.abs(diff[:, start["joint_vel"]]) <= 0.5 + 1e-5)
    assert np.abs(diff[:, start["joint_vel"]]).max() > 0.1
    assert np.all(np.abs(diff[:, start["projected_gravity"]]) <= 0.05 + 1e-6)
    for name in lay:
        if name not in rnd.obs_noise:
            np.testing.assert_allclose(diff[:, start[name]], 0.0, atol=1e-6)
    np.testing.assert_allclose(critic, clean.get_observations()["critic"].numpy(), atol=1e-6)


def test_an_unknown_observation_term_is_refused(mos, ref):
    with pytest.raises(ConfigError, match="unknown observation terms"):
        make(mos, ref, RandomizationConfig(obs_noise={"joint_torque": 1.0}))


def test_a_push_changes_the_base_velocity_and_pushes_come_at_their_rate(mos, ref):
    env = make(mos, ref, RandomizationConfig(), n=4)
    v0 = env._qvel[:, :3].copy()
    env.push(np.array([1, 3]), np.array([[0.5, 0.0], [0.0, -0.2]]))
    np.testing.assert_allclose(env._qvel[:, :3] - v0, [[0, 0, 0], [0.5, 0, 0], [0, 0, 0], [0, -0.2, 0]])
    env = make(mos, ref, RandomizationConfig(push_interval_s=1.0, push_velocity_mps=0.3), n=64)
    count, speeds = 0, []
    for _ in range(200):
        hit = env.randomizer.pushes(env.dt)
        if hit is not None:
            count += len(hit[0])
            speeds.extend(np.linalg.norm(hit[1], axis=1))
    expected = 64 * 200 * env.dt / 1.0  # 256
    assert 0.8 * expected < count < 1.2 * expected
    assert max(speeds) <= 0.3 + 1e-12


@pytest.mark.parametrize("bad, match", [
    ({"kp_scale": (1.2, 0.8)}, "low <= high"),
    ({"link_mass_scale": (-1.0, 1.0)}, "link_mass_scale"),
    ({"latency_s": (0.0, 1.0)}, "latency_s"),
    ({"floor_friction": (float("nan"), 1.0)}, "floor_friction"),
    ({"push_velocity_mps": -1.0}, "push_velocity_mps"),
    ({"obs_noise": {"joint_pos": -0.1}}, "obs_noise joint_pos"),
    ({"kd_scale": (1, 2, 3)}, "kd_scale"),
])
def test_bad_ranges_are_refused(bad, match):
    with pytest.raises(ConfigError, match=match):
        RandomizationConfig(**bad)


def test_the_config_survives_config_json_and_refuses_unknown_keys():
    cfg = preset_config("robust")
    again = TrainConfig.from_dict(json.loads(json.dumps(cfg.to_dict())))
    assert again == cfg
    d = cfg.to_dict()
    d["env"]["randomization"]["gravity_scale"] = [0.9, 1.1]
    with pytest.raises(ConfigError, match="gravity_scale"):
        TrainConfig.from_dict(d)
    d = cfg.to_dict()
    del d["env"]["randomization"]  # a run saved before randomisation existed
    assert not TrainConfig.from_dict(d).env.randomization.enabled


def test_training_evaluations_run_on_nominal_physics(mos, ref, tmp_path, monkeypatch):
    """The walking criterion is judged without randomisation, whatever the training uses."""
    import rl.training.loop as T

    built = []
    real = T.MimicEnv

    def spy(robot, r, cfg, **kw):
        built.append(cfg)
        return real(robot, r, cfg, **kw)

    monkeypatch.setattr(T, "MimicEnv", spy)
    cfg = preset_config("robust")
    cfg = replace(cfg, env=replace(cfg.env, num_envs=8, threads=1), ppo=replace(cfg.ppo, num_steps_per_env=4),
                  iterations=1, eval_envs=2, eval_seconds=0.2)
    T.train(mos, ref, cfg, tmp_path / "run")
    assert built[0].randomization.enabled and not built[1].randomization.enabled


def test_the_example_file_is_the_robust_preset():
    import tomllib
    from pathlib import Path

    doc = tomllib.loads((Path(__file__).resolve().parents[1] / "examples" / "randomization.toml").read_text())
    assert RandomizationConfig.from_dict(doc) == robust_randomization()


@pytest.mark.parametrize("text, message", [
    ("kp_scale = [1.2, 0.8]\n", "low <= high"),
    ("gravity = 2\n", "randomization: unknown keys"),
    ("kp_scale = [0.9\n", "not valid TOML"),
])
def test_train_refuses_a_bad_randomization_file(cli, tmp_path, text, message):
    from gaitref.authoring.reference import make_reference, save
    from gaitref.robot import load_robot

    mos = load_robot("mos")
    ref = tmp_path / "ref.npz"
    save(make_reference(mos, GaitParams.for_robot(mos.spec.gait_defaults, vx=0.4, cycles=2)), ref)
    f = tmp_path / "r.toml"
    f.write_text(text)
    code, out, err = cli(["train", ref, "--randomization", f, "--out", tmp_path / "run", "--iterations", "1"])
    assert code == 2 and message in err and "Traceback" not in err
    assert not (tmp_path / "run").exists()
