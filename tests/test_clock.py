"""The learned and steered clocks (issue 26): the policy sets the rate at which the reference's phase advances."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch

from gaitref.authoring import reference
from gaitref.authoring.gait import GaitParams
from gaitref.errors import ConfigError, PlayerError
from gaitref.simulation.timing import (
    CLOCK_RATE_RANGE,
    STEER_GAIN,
    at_phase,
    at_phase_each,
    phase_rate,
    start_rates,
    steered_rate,
)
from rl.config import EnvConfig, PPOConfig, TrainConfig
from rl.env.mimic import MimicEnv

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def ref(mos):
    return reference.make_reference(mos, GaitParams.for_robot(mos.spec.gait_defaults, vx=0.4, cycles=3))


def test_a_cycle_is_read_at_whole_frames_and_interpolated_between_them_looping():
    cycle = np.arange(5.0)[:, None] * np.array([1.0, -2.0])  # (5, 2)
    np.testing.assert_array_equal(at_phase(cycle, np.array([0, 3, 7])), cycle[[0, 3, 2]])
    np.testing.assert_allclose(at_phase(cycle, np.array([1.25, 3.0])), [[1.25, -2.5], [3.0, -6.0]])
    np.testing.assert_allclose(at_phase(cycle, np.array([4.5])), [[2.0, -4.0]])  # halfway from the last to the first
    each = np.stack([cycle, 2 * cycle])
    np.testing.assert_allclose(at_phase_each(each, np.array([0.5, 0.5])), [[0.5, -1.0], [1.0, -2.0]])
    np.testing.assert_array_equal(at_phase_each(each, np.array([2, 6])), [cycle[2], 2 * cycle[1]])


def test_the_rate_is_the_references_at_zero_and_stays_in_its_range():
    assert phase_rate(0.0) == 1.0
    r = phase_rate(np.array([-100.0, -0.2, 0.2, 100.0]))
    np.testing.assert_allclose(r, [CLOCK_RATE_RANGE[0], 0.9, 1.1, CLOCK_RATE_RANGE[1]])


@pytest.mark.parametrize("bad", [{"clock": "fast"}, {"clock_rate_range": (1.2, 1.5)}, {"clock_rate_range": (0.5,)},
                                 {"clock_rate_range": (-3.5, 1.0)}, {"clock_gain": 0.0}, {"clock_gain": 10.5},
                                 {"clock_gain": float("nan")}, {"clock_starts": "ahead"}])
def test_bad_clock_settings_are_refused(bad):
    with pytest.raises(ConfigError, match="clock"):
        EnvConfig(**bad)


def test_a_zero_clock_action_is_the_references_clock(mos, ref):
    """Under the learned clock, a clock action of zero gives the reference clock's rollout, reward for reward."""
    rng = np.random.default_rng(1)
    envs = [MimicEnv(mos, ref, EnvConfig(num_envs=4, threads=1, action_offset="reference", clock=c), seed=3)
            for c in ("reference", "learned")]
    assert envs[0].num_actions == mos.nj and envs[1].num_actions == mos.nj + 1
    for _ in range(12):
        a = rng.normal(0, 0.3, (4, mos.nj)).astype(np.float32)
        out = [envs[0].step(torch.from_numpy(a)),
               envs[1].step(torch.from_numpy(np.concatenate([a, np.zeros((4, 1), np.float32)], axis=1)))]
        for x, y in zip(out[0][:3], out[1][:3], strict=True):
            if isinstance(x, torch.Tensor):
                torch.testing.assert_close(x, y, rtol=0, atol=1e-6)
            else:
                torch.testing.assert_close(x["policy"], y["policy"], rtol=0, atol=1e-6)
    np.testing.assert_allclose(envs[1].phase(), envs[0].phase())


@pytest.mark.parametrize("gain, rates", [(0.5, (0.8, 1.0, 1.25)), (1.5, (-1.2, 0.3, 1.25))])
def test_the_policys_rate_moves_the_phase_the_anchor_and_the_imitated_frame(mos, ref, gain, rates):
    """The phase advances by 1 + gain * action frames per step, backwards in time for a negative rate."""
    env = MimicEnv(mos, ref, EnvConfig(num_envs=3, threads=1, action_offset="reference", clock="learned",
                                       clock_rate_range=(-1.3, 1.3), clock_gain=gain, episode_s=60.0), seed=0)
    env.reset_envs(np.arange(3), phases=np.array([0, 0, 0]))
    rates = np.array(rates)
    a = np.zeros((3, mos.nj + 1), np.float32)
    a[:, -1] = (rates - 1.0) / gain
    for k in range(1, 11):
        env.step(torch.from_numpy(a))
        np.testing.assert_allclose(env.phase(), np.mod(k * rates, env.fpc), atol=1e-9)
    np.testing.assert_allclose(env.clock_rate, rates)
    # the zero action's targets and the imitation's compared frame are the cycle at that fractional phase
    np.testing.assert_allclose(env.action_offset(), at_phase(env.cycle_q, env.phase()), atol=1e-12)
    np.testing.assert_allclose(env.last_quantities.q_ref, at_phase(env.cycle_q, env.phase())[:, env.imitated],
                               atol=1e-12)
    angle = 2 * np.pi * env.phase() / env.fpc
    obs = env.get_observations()["policy"].numpy()
    np.testing.assert_allclose(obs[:, -2:], np.stack([np.sin(angle), np.cos(angle)], axis=1), atol=1e-6)


def test_the_steered_rate_moves_by_gain_per_second_and_stays_in_its_range():
    np.testing.assert_allclose(steered_rate(np.array([1.0, 1.0, -1.2]), np.array([-1.0, 0.0, -5.0]), (-1.3, 1.3),
                                            STEER_GAIN, 0.02), [1.0 - STEER_GAIN * 0.02, 1.0, -1.3])
    assert EnvConfig(clock="steered").clock_gain_value == STEER_GAIN
    assert EnvConfig(clock="learned").clock_gain_value == 0.5 and EnvConfig(clock_gain=2.0).clock_gain_value == 2.0


def test_the_steered_clock_is_a_state_drawn_at_resets_observed_and_moved_by_the_action(mos, ref):
    """Training episodes start at rates drawn from the range, the reference's velocities scaled by them; the policy
    observes the rate; its last action moves it by gain x dt per step; a negative rate plays the cycle backwards."""
    cfg = EnvConfig(num_envs=64, threads=1, action_offset="reference", clock="steered", clock_rate_range=(-1.3, 1.3),
                    episode_s=60.0)
    env = MimicEnv(mos, ref, cfg, seed=0)
    assert env.num_actions == mos.nj + 1 and env.layout.actor[-1] == ("clock_rate", 1)
    j = np.arange(64) % env.fpc
    env.reset_envs(np.arange(64), phases=j)
    rate = env.clock_rate.copy()
    assert np.all((rate >= -1.3) & (rate <= 1.3)) and (rate < -0.5).sum() > 5 and (rate > 0.5).sum() > 5
    np.testing.assert_allclose(env._qvel, env._init_qvel[j] * rate[:, None], atol=1e-12)
    np.testing.assert_allclose(env.get_observations()["policy"].numpy()[:, -1], rate, atol=1e-6)
    a = np.zeros((64, mos.nj + 1), np.float32)
    a[:, -1] = -1.0
    env.step(torch.from_numpy(a))
    moved = np.clip(rate - STEER_GAIN * env.dt, -1.3, 1.3)
    np.testing.assert_allclose(env.clock_rate, moved, atol=1e-6)
    np.testing.assert_allclose(env.phase(), np.mod(j + moved, env.fpc), atol=1e-6)
    fixed = MimicEnv(mos, ref, replace(cfg, num_envs=3, clock_random_start=False), seed=0)
    np.testing.assert_allclose(fixed.clock_rate, 1.0)  # evaluations and players start at the reference's rate


def test_toward_starts_lie_on_the_side_of_the_range_whose_played_reference_moves_along_the_command():
    rng = np.random.default_rng(0)
    along = np.repeat([1.0, -1.0, 0.0], 400)
    r = start_rates(rng, 1200, (-1.3, 1.5), along)
    fwd, back, free = r[:400], r[400:800], r[800:]
    assert fwd.min() >= 0.0 and fwd.max() <= 1.5 and back.min() >= -1.3 and back.max() <= 0.0
    assert free.min() < -0.5 and free.max() > 0.5  # no preference: the whole range
    assert abs(back.mean() + 0.65) < 0.1 and abs(fwd.mean() - 0.75) < 0.1  # uniform on each side
    only_forward = start_rates(rng, 200, (0.75, 1.3), -np.ones(200))  # nothing reverses: the whole range
    assert only_forward.min() >= 0.75 and only_forward.max() <= 1.3
    # "range" draws are the same stream as before the rule existed
    np.testing.assert_array_equal(start_rates(np.random.default_rng(5), 7, (-1.3, 1.3)),
                                  np.random.default_rng(5).uniform(-1.3, 1.3, size=7))


def test_an_env_starts_a_backward_reference_played_backwards_for_a_forward_target(mos):
    back = reference.make_reference(mos, GaitParams.for_robot(mos.spec.gait_defaults, vx=-0.4, cycles=3))
    cfg = EnvConfig(num_envs=32, threads=1, action_offset="reference", clock="steered", clock_rate_range=(-1.3, 1.3),
                    target=(0.6, 0.0, 0.0), clock_starts="toward")
    env = MimicEnv(mos, back, cfg, seed=0)
    assert np.all(env.reference_along_command(np.arange(32)) < 0)
    assert env.clock_rate.max() <= 0.0 and env.clock_rate.min() < -0.5
    j = np.arange(32) % env.fpc
    env.reset_envs(np.arange(32), phases=j)  # the start state moves forward: the reverse of the reference's
    assert np.all(env._qvel[:, 0] * env._init_qvel[j, 0] <= 0) and env._qvel[:, 0].mean() > 0.1
    ahead = MimicEnv(mos, back, replace(cfg, target=(-0.3, 0.0, 0.0)), seed=0)
    assert ahead.clock_rate.min() >= 0.0


def test_the_critic_chooses_the_steered_clocks_start(mos, ref):
    """critic_start_rate returns the candidate rate whose start states the critic values most, the rate observed
    in them being the candidate's."""
    from rl.env.clock_start import critic_start_rate

    env = MimicEnv(mos, ref, EnvConfig(num_envs=16, threads=1, action_offset="reference", clock="steered",
                                       clock_rate_range=(-1.3, 1.3), clock_random_start=False), seed=0)
    seen = []

    def critic(obs):
        rate = obs["policy"][:, -1:]
        seen.append(rate.numpy().ravel().copy())
        return -(rate - 0.3) ** 2

    grid = np.linspace(-1.3, 1.3, 16)
    assert critic_start_rate(env, critic) == pytest.approx(grid[np.argmin(np.abs(grid - 0.3))])
    np.testing.assert_allclose(seen[0], grid, atol=1e-6)
    with pytest.raises(ConfigError, match="clock_start_rate"):
        EnvConfig(clock="steered", clock_rate_range=(0.75, 1.3), clock_start_rate=-1.0)
    # starts "toward" the command: the candidates are only the rates training starts at
    toward = MimicEnv(mos, ref, replace(env.cfg, clock_starts="toward", target=(0.6, 0.0, 0.0)), seed=0)
    seen.clear()
    assert critic_start_rate(toward, critic) == pytest.approx(np.linspace(0.0, 1.3, 16)[3])  # 0.26, nearest 0.3
    assert min(seen[0]) == pytest.approx(0.0) and max(seen[0]) == pytest.approx(1.3)
    against = MimicEnv(mos, ref, replace(toward.cfg, target=(-0.3, 0.0, 0.0)), seed=0)
    seen.clear()
    assert critic_start_rate(against, critic) == pytest.approx(0.0)  # the best of -1.3..0 for a critic peaked at 0.3
    assert min(seen[0]) == pytest.approx(-1.3) and max(seen[0]) == pytest.approx(0.0)


@pytest.mark.parametrize("clock, gain", [("learned", 0.8), ("steered", 2.0)])
def test_a_learned_clock_policy_plays_with_the_trainings_phase_and_targets(tmp_path, mos, ref_file, clock, gain):
    """Trained with the learned clock, the exported policy says so; the ONNX controller advances its phase by the
    rate the network sets and gives the training environment's targets; a mirror keeps the rate's action;
    ``bench/clock_gait.py`` reports its rhythm, stride and rate."""
    from gaitref.deploy import controller, policy_file
    from rl.env.symmetry import Mirror
    from rl.training.loop import train

    ref = reference.load(ref_file, mos)

    cfg = TrainConfig(env=EnvConfig(num_envs=8, threads=1, action_offset="reference", clock=clock, clock_gain=gain),
                      iterations=2, save_interval=1, eval_interval=1, eval_envs=2, eval_seconds=0.2,
                      ppo=PPOConfig(num_steps_per_env=4, actor_hidden=(8,), critic_hidden=(8,)))
    run = train(mos, ref, cfg, tmp_path / "run")
    rows = list(csv.DictReader((run / "progress.csv").open()))
    assert rows and all(CLOCK_RATE_RANGE[0] <= float(r["clock_rate"]) <= CLOCK_RATE_RANGE[1] for r in rows)
    meta = json.loads((run / "policy.json").read_text())
    assert meta["clock"]["kind"] == clock and meta["clock"]["rate_range"] == list(CLOCK_RATE_RANGE)
    info = policy_file.read_policy_info(run / "policy.json")
    assert meta["clock"]["gain"] == gain and info.clock_gain == gain and info.clock_kind == clock
    if clock == "steered":  # evaluations, the policy file and the run's config start where the critic chose
        from rl.runs.folder import load_run_config

        starts = [float(r["clock_start_rate"]) for r in rows if r["clock_start_rate"]]
        assert starts and all(CLOCK_RATE_RANGE[0] <= v <= CLOCK_RATE_RANGE[1] for v in starts)
        assert meta["clock"]["start_rate"] == pytest.approx(starts[-1]) == info.clock_start_rate
        assert load_run_config(run)["train"]["env"]["clock_start_rate"] == pytest.approx(starts[-1])
        cfg = replace(cfg, env=replace(cfg.env, clock_start_rate=starts[-1]))
    assert info.clock_rate_range == CLOCK_RATE_RANGE and info.num_actions == mos.nj + 1
    env = MimicEnv(mos, ref, replace(cfg.env, num_envs=1, clock_random_start=False), seed=0)
    env.reset_envs(np.array([0]), phases=np.array([4]))
    ctrl = controller.PolicyController(run / "policy.onnx", info, phase=4)
    for _ in range(6):
        sensors = controller.Sensors(base_quat_wxyz=env._qpos[0, 3:7].copy(), base_ang_vel=env._qvel[0, 3:6].copy(),
                                     joint_pos=env._qpos[0, env.index.qpos].copy(),
                                     joint_vel=env._qvel[0, env.index.dof].copy())
        obs = ctrl.observation(sensors, env.command)
        np.testing.assert_allclose(obs[0], env.get_observations()["policy"].numpy()[0], atol=2e-5)
        a = ctrl.actions(obs)
        assert a.shape == (mos.nj + 1,)
        expected = env.action_offset()[0] + cfg.env.action_scale * a[:mos.nj]
        np.testing.assert_allclose(ctrl.step(sensors, env.command), expected, atol=1e-9)
        env.step(torch.from_numpy(a[None].astype(np.float32)))
        assert ctrl.frame == pytest.approx(float(env.phase()[0]), abs=1e-6)
        assert ctrl.clock_rate == pytest.approx(float(env.clock_rate[0]), abs=1e-6)
    m = Mirror(env)
    assert m.action_perm[-1] == mos.nj and m.action_sign[-1] == 1.0
    out = tmp_path / "gait.json"
    p = subprocess.run([sys.executable, str(ROOT / "bench" / "clock_gait.py"), str(run), "--ref", str(ref_file),
                        "--robots", "2", "--seconds", "0.5", "--json", str(out)], capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stderr
    gait = json.loads(out.read_text())
    assert gait["clock"] == clock and gait["reference_vx_mps"] == pytest.approx(0.4)
    assert CLOCK_RATE_RANGE[0] <= gait["clock_rate_mean"] <= CLOCK_RATE_RANGE[1]
    assert len(gait["clock_rate_by_cycle_eighth"]) == 8
    if clock == "learned":  # bench/armature_share.py: the rotors' share of the torque, and replays on less armature
        out = tmp_path / "share.json"
        p = subprocess.run([sys.executable, str(ROOT / "bench" / "armature_share.py"), str(run), "--ref",
                            str(ref_file), "--robots", "2", "--seconds", "0.5", "--scales", "1,0", "--json", str(out)],
                           capture_output=True, text=True, timeout=300)
        assert p.returncode == 0, p.stderr
        full, none = json.loads(out.read_text())["rows"]
        legs = mos.leg_index.ravel()
        np.testing.assert_allclose(full["leg_armature_kgm2"], mos.armature[legs])
        assert 0.0 < full["rotor_torque_share"] < 1.0 and none["rotor_torque_share"] == 0.0
        assert none["envelope_fraction_without_rotor_torque"] == pytest.approx(none["leg_envelope_fraction"])


@pytest.mark.parametrize("clock, message", [({"kind": "fast"}, "kind"), ({"kind": "learned"}, "rate_range"),
                                            ({"kind": "learned", "rate_range": [0.8, 1.2], "gain": -1}, "gain"),
                                            ({"kind": "steered", "rate_range": [-1, 1], "gain": 2.5}, "clock_rate")])
def test_a_policy_file_with_a_bad_clock_is_refused_in_one_line(tmp_path, tiny_run, clock, message):
    from gaitref.deploy import policy_file

    meta = json.loads((tiny_run.path / "policy.json").read_text())
    meta["clock"] = clock
    bad = tmp_path / "policy.json"
    bad.write_text(json.dumps(meta))
    with pytest.raises(PlayerError, match=message):
        policy_file.read_policy_info(bad)


def test_a_controller_refuses_a_network_whose_outputs_the_file_does_not_describe(tmp_path, tiny_run):
    from gaitref.deploy import controller, policy_file

    meta = json.loads((tiny_run.path / "policy.json").read_text())
    meta["clock"] = {"kind": "learned", "rate_range": [0.8, 1.2], "gain": 0.5}
    (tmp_path / "policy.json").write_text(json.dumps(meta))
    info = policy_file.read_policy_info(tmp_path / "policy.json")
    with pytest.raises(PlayerError, match="actions"):
        controller.PolicyController(tiny_run.path / "policy.onnx", info)
