"""The exploration noise's ceiling (rl.training.noise): the schedule, the cap on rsl-rl's distribution, training."""

from __future__ import annotations

import csv
import math

import pytest
import torch

from gaitref.authoring import reference
from gaitref.authoring.gait import GaitParams
from gaitref.errors import ConfigError
from rl.config import EnvConfig, PPOConfig, TrainConfig
from rl.training.noise import cap_noise_std, noise_ceiling


def test_the_ceiling_holds_then_falls_geometrically_then_holds_the_final_std():
    decay = (1000, 3000)
    assert noise_ceiling(0, 0.25, 0.05, decay) == 0.25
    assert noise_ceiling(1000, 0.25, 0.05, decay) == 0.25
    assert noise_ceiling(2000, 0.25, 0.05, decay) == pytest.approx(math.sqrt(0.25 * 0.05))
    assert noise_ceiling(3000, 0.25, 0.05, decay) == pytest.approx(0.05)
    assert noise_ceiling(10**9, 0.25, 0.05, decay) == 0.05
    values = [noise_ceiling(s, 0.25, 0.05, decay) for s in range(0, 4000, 50)]
    assert all(b <= a for a, b in zip(values, values[1:], strict=False))
    assert noise_ceiling(10**9, 0.25, 0.0, decay) == math.inf  # off


@pytest.mark.parametrize("std_type", ["scalar", "log"])
def test_the_cap_lowers_only_the_stds_above_the_ceiling(std_type):
    from rsl_rl.models import MLPModel
    from tensordict import TensorDict

    obs = TensorDict({"policy": torch.zeros(2, 3)}, batch_size=[2])
    actor = MLPModel(obs, {"actor": ["policy"]}, "actor", 4, hidden_dims=(8,),
                     distribution_cfg={"class_name": "GaussianDistribution", "init_std": 0.3, "std_type": std_type})
    param = actor.distribution.std_param if std_type == "scalar" else actor.distribution.log_std_param
    with torch.no_grad():
        start = torch.tensor([0.05, 0.1, 0.3, 0.5])
        param.copy_(start if std_type == "scalar" else start.log())
    cap_noise_std(actor, 0.2)
    actor(obs, stochastic_output=True)
    torch.testing.assert_close(actor.output_std[0], torch.tensor([0.05, 0.1, 0.2, 0.2]))
    cap_noise_std(actor, math.inf)  # the schedule off: nothing changes
    actor(obs, stochastic_output=True)
    torch.testing.assert_close(actor.output_std[0], torch.tensor([0.05, 0.1, 0.2, 0.2]))


@pytest.mark.parametrize("bad, match", [
    (dict(init_noise_std=0.25, final_noise_std=0.5), "only lowers"),
    (dict(final_noise_std=-0.1), "final_noise_std"),
    (dict(noise_decay_samples=(4000, 1000)), "start < end"),
    (dict(noise_decay_samples=(1000,)), "two sample counts"),
])
def test_bad_noise_schedules_are_refused(bad, match):
    with pytest.raises(ConfigError, match=match):
        PPOConfig(**bad)


def test_a_training_run_keeps_the_std_under_the_ceiling_and_its_config_round_trips(tmp_path, mos):
    """With the decay over the first two iterations' samples, every iteration's mean action std is at most
    its ceiling; in the last checkpoint no std is above the final one and the largest is at it (PPO would have
    raised some: entropy bonus); the saved config reads back with the schedule."""
    from rl.runs.folder import load_run_config
    from rl.training.loop import train

    ref = reference.make_reference(mos, GaitParams.for_robot(mos.spec.gait_defaults, vx=0.4, cycles=3))
    per_it = 8 * 4
    ppo = PPOConfig(num_steps_per_env=4, actor_hidden=(8,), critic_hidden=(8,), init_noise_std=0.5,
                    final_noise_std=0.1, noise_decay_samples=(0, 2 * per_it))
    cfg = TrainConfig(env=EnvConfig(num_envs=8, threads=1), ppo=ppo, iterations=4, save_interval=2,
                      eval_interval=4, eval_envs=2, eval_seconds=0.2)
    run = train(mos, ref, cfg, tmp_path / "run")
    rows = list(csv.DictReader((run / "progress.csv").open()))
    for row in rows:
        ceiling = noise_ceiling(int(row["samples"]), 0.5, 0.1, (0, 2 * per_it))
        assert float(row["action_std"]) <= ceiling + 1e-6
    last = sorted((run / "checkpoints").glob("model_*.pt"), key=lambda p: int(p.stem.split("_")[1]))[-1]
    std = torch.load(last, weights_only=True)["actor_state_dict"]["distribution.std_param"]
    assert float(std.max()) == pytest.approx(0.1, abs=1e-6) and float(std.min()) > 0.0
    loaded = TrainConfig.from_dict(load_run_config(run)["train"])
    assert loaded.ppo.final_noise_std == 0.1 and loaded.ppo.noise_decay_samples == (0, 2 * per_it)
