"""The training environment: shapes, determinism, resets, phase, rsl-rl contract."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from gaitref import reference
from gaitref.gait import GaitParams
from rl.config import EnvConfig
from rl.env import MimicEnv


@pytest.fixture(scope="module")
def ref(mos):
    return reference.make_reference(mos, GaitParams.for_robot(mos.spec.gait_defaults, vx=0.4, cycles=3))


def make(mos, ref, n=8, seed=0, **kw) -> MimicEnv:
    return MimicEnv(mos, ref, EnvConfig(num_envs=n, threads=1, **kw), seed=seed)


def test_reset_and_step_shapes(mos, ref):
    """Observations are (N, d) per group; rewards and dones are (N,); time-outs are in extras."""
    env = make(mos, ref)
    obs = env.get_observations()
    assert obs["policy"].shape == (8, env.layout.size("actor"))
    assert obs["critic"].shape == (8, env.layout.size("critic"))
    obs, rew, done, extras = env.step(torch.zeros(8, env.num_actions))
    assert rew.shape == (8,) and done.shape == (8,) and done.dtype == torch.bool
    assert extras["time_outs"].shape == (8,)
    assert env.num_actions == mos.nj


def test_same_seed_same_rollout(mos, ref):
    """Two environments with one seed and the same actions produce identical observations and rewards."""
    rng = np.random.default_rng(3)
    actions = [torch.from_numpy(rng.normal(size=(8, mos.nj)).astype(np.float32)) for _ in range(30)]
    outs = []
    for _ in range(2):
        env = make(mos, ref, seed=7)
        outs.append([(o["policy"].clone(), r.clone()) for o, r, _, _ in (env.step(a) for a in actions)])
    for (o1, r1), (o2, r2) in zip(*outs, strict=True):
        assert torch.equal(o1, o2) and torch.equal(r1, r2)


def test_a_fallen_robot_is_penalised_once_and_reset(mos, ref):
    """Pushing the base below the fall height gives -50 (plus small terms) once, then a fresh episode."""
    env = make(mos, ref, n=4)
    env.step(torch.zeros(4, mos.nj))
    env._qpos[1, 2] = 0.2  # drop env 1's base below 0.33 m
    _, rew, done, extras = env.step(torch.zeros(4, mos.nj))
    assert bool(done[1]) and not bool(extras["time_outs"][1])
    assert rew[1].item() < -49 and rew[1].item() > -51
    assert not done[[0, 2, 3]].any()
    assert env.ep_len[1] == 0 and env._qpos[1, 2] > 0.33
    _, rew2, done2, _ = env.step(torch.zeros(4, mos.nj))
    assert not bool(done2[1]) and rew2[1].item() > -1


def test_time_outs_are_reported_as_time_outs(mos, ref):
    """At the maximum episode length, done is set with time_outs True."""
    env = make(mos, ref, n=2, episode_s=0.1)
    for _ in range(4):
        _, _, done, extras = env.step(torch.zeros(2, mos.nj))
        assert not done.any()
    _, _, done, extras = env.step(torch.zeros(2, mos.nj))
    assert done.all() and extras["time_outs"].all()


def test_phase_advances_with_time(mos, ref):
    """The phase observation advances one reference frame per control step and wraps per cycle."""
    env = make(mos, ref, n=1)
    layout = dict(env.layout.actor)
    start = sum(n for name, n in env.layout.actor[: [b for b, _ in env.layout.actor].index("phase")])
    assert layout["phase"] == 2
    phases = []
    for _ in range(env.fpc + 3):
        o = env.get_observations()["policy"][0, start : start + 2].numpy()
        phases.append(np.arctan2(o[0], o[1]) % (2 * np.pi))
        env.step(torch.zeros(1, mos.nj))
    steps = np.diff(np.unwrap(phases))
    np.testing.assert_allclose(steps, 2 * np.pi / env.fpc, atol=1e-5)


def test_reference_state_initialisation_starts_in_the_reference(mos, ref):
    """After a reset, joint positions equal a frame of the reference's steady cycle at the observed phase."""
    env = make(mos, ref, n=6, seed=1)
    q = env._qpos[:, env.index.qpos]
    expected = env.cycle_q[env.phase0]
    np.testing.assert_allclose(q, expected, atol=1e-12)
    assert len(set(env.phase0.tolist())) > 1  # random phases
