"""Training configuration: small frozen dataclasses, one per concept, turned into rsl-rl's dict at the boundary.

PPO settings keep legged_gym's defaults (as the paper did) except where a 2-core CPU forces a
change: far fewer environments (the paper: 4096 robots x 96 steps per iteration on a GPU) and
smaller networks; see ``docs/training.md`` for the measurements behind the defaults.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields
from typing import Any

from gaitref.errors import GaitrefError


def _check_known(cls: type, d: dict[str, Any]) -> None:
    names = {f.name for f in fields(cls)}
    unknown = set(d) - names
    if unknown:
        raise GaitrefError(f"unknown {cls.__name__} keys {sorted(unknown)} (valid: {sorted(names)})")


@dataclass(frozen=True)
class EnvConfig:
    """The training environment.

    Attributes:
        num_envs: parallel simulations.
        episode_s: maximum episode length [s] (paper / legged_gym: 20 s).
        target: commanded (vx [m/s], vy [m/s], wz [rad/s]) the policy learns to walk at.
        weighting: imitation/performance weighting (``ada``, ``dm0.2`` ... ``ni``, ``dm:<w>``).
        action_scale: joint target offset from the nominal posture per unit action [rad].
        solver_iterations: MuJoCo constraint-solver iterations (the check uses 10).
        threads: MuJoCo batch threads (0: one per CPU).
    """

    num_envs: int = 1024
    episode_s: float = 20.0
    target: tuple[float, float, float] = (0.4, 0.0, 0.0)
    weighting: str = "ada"
    action_scale: float = 0.25
    solver_iterations: int = 4
    threads: int = 0

    def __post_init__(self) -> None:
        if self.num_envs < 1:
            raise GaitrefError(f"num_envs must be >= 1 (got {self.num_envs})")
        if self.episode_s <= 0:
            raise GaitrefError(f"episode_s must be > 0 (got {self.episode_s})")
        if len(self.target) != 3:
            raise GaitrefError(f"target must be (vx, vy, wz) (got {self.target})")
        if self.action_scale <= 0 or self.solver_iterations < 1:
            raise GaitrefError("action_scale must be > 0 and solver_iterations >= 1")


@dataclass(frozen=True)
class PPOConfig:
    """PPO + GAE (legged_gym defaults unless noted)."""

    num_steps_per_env: int = 24
    num_learning_epochs: int = 5
    num_mini_batches: int = 4
    clip_param: float = 0.2
    gamma: float = 0.99
    lam: float = 0.95
    value_loss_coef: float = 1.0
    entropy_coef: float = 0.01
    learning_rate: float = 1e-3
    max_grad_norm: float = 1.0
    schedule: str = "adaptive"
    desired_kl: float = 0.01
    init_noise_std: float = 1.0
    actor_hidden: tuple[int, ...] = (256, 128, 64)  # legged_gym: (512, 256, 128); smaller for a CPU
    critic_hidden: tuple[int, ...] = (256, 128, 64)
    activation: str = "elu"
    mixed_precision: bool = False  # bf16 autocast in the PPO update


@dataclass(frozen=True)
class TrainConfig:
    """A training run."""

    env: EnvConfig = field(default_factory=EnvConfig)
    ppo: PPOConfig = field(default_factory=PPOConfig)
    iterations: int = 300
    save_interval: int = 50
    seed: int = 1

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> TrainConfig:
        """Inverse of :meth:`to_dict`; unknown keys anywhere are errors."""
        _check_known(cls, d)
        env = dict(d.get("env", {}))
        ppo = dict(d.get("ppo", {}))
        _check_known(EnvConfig, env)
        _check_known(PPOConfig, ppo)
        if "target" in env:
            env["target"] = tuple(env["target"])
        for k in ("actor_hidden", "critic_hidden"):
            if k in ppo:
                ppo[k] = tuple(ppo[k])
        rest = {k: v for k, v in d.items() if k not in ("env", "ppo")}
        return cls(env=EnvConfig(**env), ppo=PPOConfig(**ppo), **rest)

    def rsl_rl_dict(self) -> dict[str, Any]:
        """The train_cfg dict of rsl-rl-lib 5.x's OnPolicyRunner."""
        p = self.ppo
        return {
            "num_steps_per_env": p.num_steps_per_env,
            "save_interval": self.save_interval,
            "check_for_nan": True,
            "obs_groups": {"actor": ["policy"], "critic": ["critic"]},
            "algorithm": {
                "class_name": "PPO", "num_learning_epochs": p.num_learning_epochs,
                "num_mini_batches": p.num_mini_batches, "clip_param": p.clip_param, "gamma": p.gamma, "lam": p.lam,
                "value_loss_coef": p.value_loss_coef, "entropy_coef": p.entropy_coef,
                "learning_rate": p.learning_rate, "max_grad_norm": p.max_grad_norm, "schedule": p.schedule,
                "desired_kl": p.desired_kl, "use_mixed_precision": p.mixed_precision,
            },
            "actor": {
                "class_name": "MLPModel", "hidden_dims": list(p.actor_hidden), "activation": p.activation,
                "obs_normalization": True,
                "distribution_cfg": {"class_name": "GaussianDistribution", "init_std": p.init_noise_std,
                                     "std_type": "scalar"},
            },
            "critic": {"class_name": "MLPModel", "hidden_dims": list(p.critic_hidden), "activation": p.activation,
                       "obs_normalization": True},
        }
