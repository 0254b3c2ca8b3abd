"""Named training presets: ``paper`` (the paper's exact setting), ``default`` (what learns fastest here)
and ``robust`` (the default plus domain randomisation, for a policy meant for a real robot).

The dataclass defaults in :mod:`rl.config` are the paper's setting: Table 3 rewards, legged_gym's
PPO, 20 s episodes. :func:`default_config` changes only what the measurements in
``docs/training.md`` showed to shorten time-to-walk or improve the gait on a 2-core CPU; every
change is listed there with its figures.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

from gaitref.errors import ConfigError
from rl.config import EnvConfig, PPOConfig, TrainConfig
from rl.randomization import robust_randomization
from rl.rewards import default_rewards, with_fine_tracking


def cpu_has_native_bf16() -> bool:
    """Whether this CPU computes bf16 in hardware (AVX512-BF16 or AMX), so that a bf16-autocast PPO update is
    faster than fp32; elsewhere autocast would emulate bf16 and be slower."""
    import torch

    probes = (getattr(torch.cpu, "_is_avx512_bf16_supported", None), getattr(torch.cpu, "_is_amx_tile_supported", None))
    try:
        return any(bool(p()) for p in probes if p is not None)
    except RuntimeError:
        return False


def paper_config() -> TrainConfig:
    """The paper's setting: Table 3 with Eqs. 2, 4, 6 and legged_gym's PPO (on this CPU: 2048 x 24 samples)."""
    return TrainConfig(preset="paper")


def default_config() -> TrainConfig:
    """The shipped default: the paper's reward plus the reference's rhythm (quickened for a target faster
    than the reference, :mod:`rl.cadence`), residual actions, PPO settings for a CPU (a KL target of 0.03 for
    the adaptive learning rate, a bf16 update where the CPU computes bf16 natively), and MuJoCo's PGS solver
    in training (the same gait as Newton's on this scene, cheaper per step; ``bench/bench_physics.py``)."""
    return TrainConfig(
        env=EnvConfig(num_envs=1024, rewards=default_rewards(), random_initial_episode_length=True,
                      action_offset="reference", cadence="target", solver="pgs"),
        ppo=PPOConfig(entropy_coef=0.001, init_noise_std=0.25, actor_hidden=(128, 128), critic_hidden=(128, 128),
                      desired_kl=0.03, mixed_precision=cpu_has_native_bf16()),
        preset="default",
    )


def robust_config() -> TrainConfig:
    """The default plus domain randomisation (:func:`rl.randomization.robust_randomization`):
    friction, masses, gains, latency, observation noise and pushes (``docs/robustness.md``)."""
    base = default_config()
    return replace(base, env=replace(base.env, randomization=robust_randomization()), preset="robust")


def on_command_box(cfg: TrainConfig) -> TrainConfig:
    """``cfg`` (its ``env.commands`` set: training on a gait library) with, except under the paper
    preset, half of the velocity terms' scales on their fine twins (:func:`rl.rewards.with_fine_tracking`;
    measured in ``docs/parameterized.md``)."""
    if cfg.env.commands is None:
        raise ConfigError("on_command_box needs a config with a command box (env.commands)")
    if cfg.preset == "paper":
        return cfg
    return replace(cfg, env=replace(cfg.env, rewards=with_fine_tracking(cfg.env.rewards)))


PRESETS: dict[str, Callable[[], TrainConfig]] = {"default": default_config, "paper": paper_config,
                                                 "robust": robust_config}


def preset_config(name: str) -> TrainConfig:
    """The :class:`TrainConfig` of a named preset."""
    try:
        return PRESETS[name]()
    except KeyError:
        raise ConfigError(f"unknown preset {name!r} (presets: {', '.join(PRESETS)})") from None
