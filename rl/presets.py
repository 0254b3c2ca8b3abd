"""Named training presets: ``paper`` (the paper's exact setting), ``default`` (what learns fastest here)
and ``robust`` (the default plus domain randomisation, for a policy meant for a real robot).

The dataclass defaults in :mod:`rl.config` are the paper's setting: Table 3 rewards, legged_gym's
PPO, 20 s episodes. :func:`default_config` changes only what the measurements in
``docs/training.md`` showed to shorten time-to-walk or improve the gait on a 2-core CPU; every
change is listed there with its figures.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, fields, replace
from typing import Any

from gaitref.errors import ConfigError
from rl.config import EnvConfig, PPOConfig, TrainConfig
from rl.env.randomization import RandomizationConfig, robust_randomization
from rl.rewards.terms import default_rewards, with_fine_tracking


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
    """The shipped default: the paper's reward plus the reference's rhythm, on the reference as the user gave it
    (``--retime``, :mod:`rl.env.cadence`, re-makes it with quicker steps instead), residual actions, PPO settings
    for a CPU (a KL target of 0.03 for
    the adaptive learning rate, a bf16 update where the CPU computes bf16 natively), and MuJoCo's PGS solver
    in training (the same gait as Newton's on this scene, cheaper per step; ``bench/bench_physics.py``)."""
    return TrainConfig(
        env=EnvConfig(num_envs=1024, rewards=default_rewards(), random_initial_episode_length=True,
                      action_offset="reference", solver="pgs"),
        ppo=PPOConfig(entropy_coef=0.001, init_noise_std=0.25, actor_hidden=(128, 128), critic_hidden=(128, 128),
                      desired_kl=0.03, mixed_precision=cpu_has_native_bf16()),
        preset="default",
    )


def robust_config() -> TrainConfig:
    """The default plus domain randomisation (:func:`rl.env.randomization.robust_randomization`):
    friction, masses, gains, latency, observation noise and pushes (``docs/robustness.md``)."""
    base = default_config()
    return replace(base, env=replace(base.env, randomization=robust_randomization()), preset="robust")


def on_command_box(cfg: TrainConfig) -> TrainConfig:
    """``cfg`` (its ``env.commands`` set: training on a gait library) with, except under the paper
    preset, half of the velocity terms' scales on their fine twins (:func:`rl.rewards.terms.with_fine_tracking`;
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


@dataclass(frozen=True)
class TrainOptions:
    """What a user sets on top of a preset (``gaitref train``'s options, a sweep's keys); None keeps the
    preset's value. Units as in :class:`rl.config.EnvConfig`, :class:`rl.config.PPOConfig` and
    :class:`rl.config.TrainConfig`.

    Attributes:
        target: the target (vx [m/s], vy [m/s], wz [rad/s]).
        weighting: ``ada``, ``dm0.2`` ... ``ni``, ``dm:<w>``.
        commands: a box of commands (training on a gait library; :func:`on_command_box` follows).
        randomization: replaces the preset's randomisation.
        reward_groups: reward group name -> {term: scale}, each replacing the preset's group.
        hidden: hidden layer sizes of both actor and critic.
        bf16: bf16 autocast in the PPO update.
    """

    target: tuple[float, float, float] | None = None
    weighting: str | None = None
    commands: tuple[tuple[float, float], tuple[float, float], tuple[float, float]] | None = None
    library_reach: str | None = None
    command_sampling: str | None = None
    command_focus: float | None = None
    command_edges: float | None = None
    num_envs: int | None = None
    episode_s: float | None = None
    num_steps_per_env: int | None = None
    hidden: tuple[int, ...] | None = None
    iterations: int | None = None
    seed: int | None = None
    save_interval: int | None = None
    eval_interval: int | None = None
    eval_seconds: float | None = None
    select: str | None = None
    select_average: int | None = None
    threads: int | None = None
    bf16: bool | None = None
    symmetry: bool | None = None
    mirror_loss: float | None = None
    entropy_coef: float | None = None
    desired_kl: float | None = None
    final_noise_std: float | None = None
    noise_decay_samples: tuple[int, int] | None = None
    num_learning_epochs: int | None = None
    num_mini_batches: int | None = None
    cadence: str | None = None
    action_offset: str | None = None
    clock: str | None = None
    clock_rate_range: tuple[float, float] | None = None
    clock_gain: float | None = None
    clock_starts: str | None = None
    target_curriculum: bool | None = None
    target_curriculum_lead: float | None = None
    target_curriculum_max_falls: float | None = None
    randomization: RandomizationConfig | None = None
    reward_groups: dict[str, dict[str, Any]] | None = None

    def given(self) -> dict[str, Any]:
        """The options that are set (not None)."""
        return {f.name: getattr(self, f.name) for f in fields(self) if getattr(self, f.name) is not None}


#: The options that set a field of the same name in EnvConfig, PPOConfig and TrainConfig (``bf16`` and ``hidden``
#: are PPOConfig's ``mixed_precision`` and both ``*_hidden``).
_ENV_OPTIONS = ("target", "weighting", "commands", "library_reach", "command_sampling", "command_focus",
                "command_edges", "num_envs", "episode_s",
                "threads", "cadence", "action_offset", "clock", "clock_rate_range", "clock_gain", "clock_starts",
                "target_curriculum", "target_curriculum_lead", "target_curriculum_max_falls", "randomization")
_PPO_OPTIONS = ("num_steps_per_env", "symmetry", "mirror_loss", "entropy_coef", "desired_kl", "final_noise_std",
                "noise_decay_samples", "num_learning_epochs", "num_mini_batches")
_RUN_OPTIONS = ("iterations", "seed", "save_interval", "eval_interval", "eval_seconds", "select", "select_average")


def build_config(preset: str, options: TrainOptions = TrainOptions()) -> TrainConfig:
    """The one way from a preset name and a user's options to a :class:`TrainConfig` (the CLI and sweeps):
    the preset, the options over it, then the command box's reward change (:func:`on_command_box`) and the
    reward groups given. Every value is validated by the config dataclasses."""
    cfg = preset_config(preset)
    o = options.given()
    ppo = {k: o[k] for k in _PPO_OPTIONS if k in o}
    if "bf16" in o:
        ppo["mixed_precision"] = o["bf16"]
    if "hidden" in o:
        ppo["actor_hidden"] = ppo["critic_hidden"] = o["hidden"]
    cfg = replace(cfg, env=replace(cfg.env, **{k: o[k] for k in _ENV_OPTIONS if k in o}),
                  ppo=replace(cfg.ppo, **ppo), **{k: o[k] for k in _RUN_OPTIONS if k in o})
    if cfg.env.commands is not None:
        cfg = on_command_box(cfg)
    if options.reward_groups is not None:
        cfg = replace(cfg, env=replace(cfg.env, rewards=cfg.env.rewards.with_groups(options.reward_groups)))
    return cfg
