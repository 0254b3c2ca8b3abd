"""Training configuration: small frozen dataclasses, one per concept, turned into rsl-rl's dict at the boundary.

PPO settings keep legged_gym's defaults (as the paper did) except where a 2-core CPU forces a
change: far fewer environments (the paper: 4096 robots x 96 steps per iteration on a GPU) and
smaller networks; see ``docs/training.md`` for the measurements behind the defaults.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields
from typing import Any

from gaitref.authoring.library import REACHES
from gaitref.defaults import PERIODIC_SECONDS, VERDICT_ROBOTS
from gaitref.errors import ConfigError
from gaitref.simulation.scene import SOLVERS
from gaitref.simulation.timing import CLOCK_GAINS, CLOCK_RATE_RANGE, CLOCK_STARTS, CLOCKS
from gaitref.validate import is_number, number_problem
from rl.env.anchor import DEFAULT_FADE_SAMPLES
from rl.env.cadence import CADENCES
from rl.env.curriculum import MAX_LEAD
from rl.env.randomization import RandomizationConfig
from rl.rewards.terms import RewardConfig, paper_rewards

#: How a run chooses the policy it exports (:mod:`rl.evaluation.selection`): its newest checkpoint, or (a command
#: box) the later checkpoint that tracks the held-out default schedule best, or the one that falls least from starts
#: drawn across the box and then tracks best, or then misses the gain band least.
SELECTIONS = ("last", "schedule", "box", "gains")
#: How a command box's commands are drawn (:mod:`rl.env.commands`, :mod:`rl.env.command_focus`).
COMMAND_SAMPLINGS = ("uniform", "focus")

#: Sane upper bounds of training settings (with the reason they exist: memory and time on one machine).
MAX_ENVS = 65_536
MAX_STEPS_PER_ENV = 10_000
MAX_ITERATIONS = 1_000_000
#: The most consecutive checkpoints one averaged candidate of a selection may hold (``select_average``).
MAX_AVERAGE = 50
MAX_HIDDEN = 4096
MAX_COMMAND = 10.0  # |vx|, |vy| [m/s], |wz| [rad/s]
ACTION_OFFSETS = ("nominal", "reference", "adaptive")
ACTIVATIONS = ("elu", "relu", "selu", "tanh", "leaky_relu", "sigmoid", "softsign", "gelu", "mish", "silu")


def _check_known(cls: type, d: dict[str, Any]) -> None:
    if not isinstance(d, dict):
        raise ConfigError(f"{cls.__name__} must be a table of settings (got {type(d).__name__})")
    names = {f.name for f in fields(cls)}
    unknown = set(d) - names
    if unknown:
        raise ConfigError(f"unknown {cls.__name__} keys {sorted(unknown)} (valid: {sorted(names)})")


def _raise_first(*problems: str | None) -> None:
    for p in problems:
        if p:
            raise ConfigError(p)


def _int_problem(name: str, value: Any, lo: int, hi: int, why: str = "") -> str | None:
    if not isinstance(value, int) or isinstance(value, bool):
        return f"{name} must be a whole number (got {value!r})"
    return number_problem(name, value, lo, hi, why=why)


def _dims_problem(name: str, dims: Any) -> str | None:
    if not isinstance(dims, tuple) or not dims:
        return f"{name} must be one or more layer sizes (got {dims!r})"
    for d in dims:
        p = _int_problem(name, d, 1, MAX_HIDDEN)
        if p:
            return f"{name}: every layer size must be a whole number in [1, {MAX_HIDDEN}] (got {d!r})"
    return None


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
        solver: MuJoCo's constraint solver in training (``gaitref.simulation.scene.SOLVERS``; the check uses Newton).
        threads: MuJoCo batch threads (0: one per CPU).
        rewards: reward terms and scales per group (default: the paper's Table 3).
        random_initial_episode_length: start the first episodes at random lengths so that time-outs
            spread over iterations (legged_gym's ``init_at_random_ep_len``).
        action_offset: what an action of zero means: ``"nominal"`` (the paper: the robot's nominal
            posture) or ``"reference"`` (the reference's joint positions at the current phase, so the
            policy learns a residual on top of the casual reference) or ``"adaptive"`` (the reference's, sliding
            toward the nominal posture while Eq. 6 discourages imitation: :mod:`rl.env.anchor`; single
            references only).
        anchor_fade_samples: with ``action_offset = "adaptive"``: environment steps, all with w^P > 1, that
            move the anchor from the reference to the nominal posture.
        anchor_share: with ``action_offset = "adaptive"``: the anchor's reference share at the start, in [0, 1]
            (a trained run's config as loaded holds its newest share: :func:`rl.runs.folder.load_run_config`).
        randomization: domain randomisation (physics, latency, noise, pushes); default: none.
        commands: with a gait library: the box of commands ((lo, hi) of vx [m/s], vy [m/s], wz [rad/s])
            each environment samples from (:mod:`rl.env.commands`); ``target`` is then the command of the
            periodic walking evaluation. None: one reference, one command (``target``).
        command_resample_s: with ``commands``: each environment draws a new command this often [s].
        zero_command_fraction: with ``commands``: share of draws that are (0, 0, 0).
        library_reach: with ``commands``: how far the library's references reach
            (:meth:`gaitref.authoring.library.GaitLibrary.reference_commands`): ``"box"`` (every command beyond
            the library's reachable box imitates the box's edge) or ``"grid"`` (a command beyond the box that the
            library's grid still holds imitates its own reference).
        command_sampling: with ``commands``: how commands are drawn (:data:`COMMAND_SAMPLINGS`): ``"uniform"`` in
            the box, or ``"focus"``: leaning toward the box's cells whose commands the policy does not yet track,
            by the running share of tracked commands in each (:mod:`rl.env.command_focus`).
        command_focus: with ``command_sampling = "focus"``: the extra weight of a cell that never tracks (a cell
            that never tracks is drawn 1 + this times as often as one that always does), in [0, 10].
        command_edges: with ``commands``: per axis, the share of drawn commands put on the box's bound of that axis
            nearest the drawn value, in [0, 1] (:meth:`rl.env.commands.CommandBox.sample`). 0 (every preset): the
            bounds are as rare as any other value, while a map of the box (:mod:`rl.evaluation.box`) scores them.
        cadence: the rhythm imitated: ``"reference"`` (the reference's own, the paper) or ``"target"``
            (a reference made for a slower walk re-made with quicker steps for a faster target,
            :mod:`rl.env.cadence`; single references only).
        target_curriculum: command the training environments a point moving from the reference's
            velocity to ``target`` as the robots track it (:mod:`rl.env.curriculum`; single references
            only; the walking evaluation always commands ``target``). Off in every preset.
        target_curriculum_lead: with ``target_curriculum``: how far the command may lead the
            achieved velocity [m/s, rad/s] and still advance; 0: the walking criterion's tolerances.
        target_curriculum_max_falls: with ``target_curriculum``: the command advances only while at most this
            share of the finished episodes of the latest iteration that had any ended in a fall; 1 (default): always.
        clock: how the reference's phase advances (:data:`gaitref.simulation.timing.CLOCKS`): ``"reference"`` (one
            frame per control step: the reference's rhythm, the paper), ``"learned"`` (the policy sets the rate
            with one more action, :func:`gaitref.simulation.timing.phase_rate`, within ``clock_rate_range``; the
            anchor, the imitation terms and the phase observation follow its phase) or ``"steered"`` (the rate is a
            state: the policy observes it, the actor term ``clock_rate``, and its last action moves it,
            :func:`gaitref.simulation.timing.steered_rate`).
        clock_rate_range: with a learned or steered clock: the lowest and highest rate, as multiples of the
            reference's (a negative lowest rate lets the policy play the reference backwards in time).
        clock_gain: the rate one unit of the clock's action adds: under ``"learned"`` rate = 1 + gain * action
            (clipped to ``clock_rate_range``; default 0.5), under ``"steered"`` per second (default 2.5 /s); in
            (0, 10], None: the clock's default (:data:`gaitref.simulation.timing.CLOCK_GAINS`). A wide range wants
            a larger gain, so that the policy's exploration noise and a small change of its mean reach its ends.
        clock_random_start: with ``clock = "steered"``: each episode starts at a rate drawn uniformly from
            ``clock_rate_range`` (the reference's joint and base velocities scaled by it), so that training sees
            the reference played at every rate, backwards too; False (evaluations, players): at
            ``clock_start_rate``.
        clock_starts: with ``clock_random_start``: where the drawn rates lie
            (:data:`gaitref.simulation.timing.CLOCK_STARTS`): ``"range"`` (anywhere in ``clock_rate_range``) or
            ``"toward"`` (in its part whose played reference moves along the command: rates >= 0 for a reference
            walking the command's way, <= 0 for one walking against it, :func:`gaitref.simulation.timing.start_rates`).
        clock_start_rate: with ``clock = "steered"``: the rate episodes start at when not drawn at random, within
            ``clock_rate_range``; 1 (the reference's) before training. Training sets it to the start its critic
            values most (:func:`rl.env.clock_start.critic_start_rate`, logged as ``clock_start_rate``): the
            evaluations, ``policy.json`` and the players start there.
    """

    num_envs: int = 2048
    episode_s: float = 20.0
    target: tuple[float, float, float] = (0.4, 0.0, 0.0)
    weighting: str = "ada"
    action_scale: float = 0.25
    solver_iterations: int = 4
    threads: int = 0
    rewards: RewardConfig = field(default_factory=paper_rewards)
    random_initial_episode_length: bool = False
    action_offset: str = "nominal"
    anchor_fade_samples: float = DEFAULT_FADE_SAMPLES
    anchor_share: float = 1.0
    randomization: RandomizationConfig = field(default_factory=RandomizationConfig)
    commands: tuple[tuple[float, float], tuple[float, float], tuple[float, float]] | None = None
    command_resample_s: float = 4.0
    zero_command_fraction: float = 0.1
    library_reach: str = "box"
    command_sampling: str = "uniform"
    command_focus: float = 1.0
    command_edges: float = 0.0
    cadence: str = "reference"
    solver: str = "newton"
    target_curriculum: bool = False
    target_curriculum_lead: float = 0.0
    target_curriculum_max_falls: float = 1.0
    clock: str = "reference"
    clock_rate_range: tuple[float, float] = CLOCK_RATE_RANGE
    clock_gain: float | None = None
    clock_random_start: bool = True
    clock_starts: str = "range"
    clock_start_rate: float = 1.0

    @property
    def clock_gain_value(self) -> float:
        """The clock's gain: :attr:`clock_gain`, or the clock's default (learned: 0.5; steered: 2.5 /s)."""
        return self.clock_gain if self.clock_gain is not None else CLOCK_GAINS.get(self.clock, CLOCK_GAINS["learned"])

    def __post_init__(self) -> None:
        if self.solver not in SOLVERS:
            raise ConfigError(f"solver must be one of {', '.join(SOLVERS)} (got {self.solver!r})")
        if self.cadence not in CADENCES:
            raise ConfigError(f"cadence must be one of {', '.join(CADENCES)} (got {self.cadence!r})")
        if self.clock not in CLOCKS:
            raise ConfigError(f"clock must be one of {', '.join(CLOCKS)} (got {self.clock!r})")
        r = self.clock_rate_range
        if not (isinstance(r, tuple) and len(r) == 2 and all(is_number(v) for v in r)
                and -3.0 <= r[0] <= 1.0 <= r[1] <= 3.0):
            raise ConfigError(f"clock_rate_range must be (lo, hi) with -3 <= lo <= 1 <= hi <= 3 (got {r!r}; a negative "
                              "rate plays the reference backwards in time)")
        if self.clock_gain is not None:
            _raise_first(number_problem("clock_gain", self.clock_gain, 0.0, 10.0, lo_open=True))
        if not isinstance(self.clock_random_start, bool):
            raise ConfigError("clock_random_start must be true or false")
        if self.clock_starts not in CLOCK_STARTS:
            raise ConfigError(f"clock_starts must be one of {', '.join(CLOCK_STARTS)} (got {self.clock_starts!r})")
        _raise_first(number_problem("clock_start_rate", self.clock_start_rate, r[0], r[1],
                                    why="within clock_rate_range"))
        target = self.target
        if not isinstance(target, tuple) or len(target) != 3 or not all(is_number(v) for v in target):
            raise ConfigError(f"target must be three numbers vx, vy, wz (got {target!r})")
        from rl.rewards.weights import parse_weighting

        if not isinstance(self.weighting, str):
            raise ConfigError(f"weighting must be a name (got {self.weighting!r})")
        parse_weighting(self.weighting)
        _raise_first(
            _int_problem("--envs (num_envs)", self.num_envs, 1, MAX_ENVS, "memory"),
            number_problem("--episode-seconds (episode_s)", self.episode_s, 0.0, 3600.0, lo_open=True, why="s"),
            *(number_problem(f"--target {n}", v, -MAX_COMMAND, MAX_COMMAND, why="m/s, m/s, rad/s")
              for n, v in zip(("vx", "vy", "wz"), target, strict=True)),
            number_problem("action_scale", self.action_scale, 0.0, 10.0, lo_open=True, why="rad"),
            _int_problem("solver_iterations", self.solver_iterations, 1, 100),
            _int_problem("threads", self.threads, 0, 1024),
            number_problem("target_curriculum_lead", self.target_curriculum_lead, 0.0, MAX_LEAD, why="m/s, rad/s"),
            number_problem("--curriculum-max-falls (target_curriculum_max_falls)", self.target_curriculum_max_falls,
                           0.0, 1.0),
            number_problem("anchor_fade_samples", self.anchor_fade_samples, 0.0, 1e12, lo_open=True, why="samples"),
            number_problem("anchor_share", self.anchor_share, 0.0, 1.0),
        )
        if not isinstance(self.rewards, RewardConfig):
            raise ConfigError("rewards must be a RewardConfig")
        if not isinstance(self.random_initial_episode_length, bool):
            raise ConfigError("random_initial_episode_length must be true or false")
        if not isinstance(self.target_curriculum, bool):
            raise ConfigError("target_curriculum must be true or false")
        if self.target_curriculum and self.commands is not None:
            raise ConfigError("target_curriculum needs one reference: a command box samples its own commands")
        if self.action_offset not in ACTION_OFFSETS:
            raise ConfigError(f"action_offset must be one of {', '.join(ACTION_OFFSETS)} (got {self.action_offset!r})")
        if self.action_offset == "adaptive" and self.commands is not None:
            raise ConfigError("the adaptive anchor needs one reference (a command box's anchors are its library's)")
        if not isinstance(self.randomization, RandomizationConfig):
            raise ConfigError("randomization must be a RandomizationConfig")
        if self.library_reach not in REACHES:
            raise ConfigError(f"library_reach must be one of {', '.join(REACHES)} (got {self.library_reach!r})")
        c = self.commands
        if c is None and (self.library_reach != "box" or self.command_sampling != "uniform"
                          or self.command_edges != 0.0):
            raise ConfigError("library_reach, command_sampling and command_edges go with a command box (commands; "
                              "--commands): one reference has neither a grid to reach along nor commands to draw")
        if c is not None:
            if not (isinstance(c, tuple) and len(c) == 3 and all(
                    isinstance(b, tuple) and len(b) == 2 and all(is_number(x) for x in b) and b[0] <= b[1] for b in c)):
                raise ConfigError(f"commands must be three (lo, hi) ranges of vx, vy, wz (got {c!r})")
            for (lo, hi), name, v in zip(c, ("vx", "vy", "wz"), target, strict=True):
                if not lo - 1e-9 <= v <= hi + 1e-9:
                    raise ConfigError(f"--target {name} {v:+g} is outside the command box [{lo:+g}, {hi:+g}]: the "
                                      "periodic evaluation runs at the target")
        _raise_first(
            number_problem("command_resample_s", self.command_resample_s, 0.0, 3600.0, lo_open=True, why="s"),
            number_problem("zero_command_fraction", self.zero_command_fraction, 0.0, 1.0),
            number_problem("command_focus", self.command_focus, 0.0, 10.0),
            number_problem("--command-edges (command_edges)", self.command_edges, 0.0, 1.0),
        )
        if self.command_sampling not in COMMAND_SAMPLINGS:
            raise ConfigError(f"command_sampling must be one of {', '.join(COMMAND_SAMPLINGS)} "
                              f"(got {self.command_sampling!r})")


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
    symmetry: bool = False  # left/right mirror augmentation of every mini-batch (rsl-rl's Symmetry, rl/env/symmetry.py)
    #: coefficient of rsl-rl's mirror loss: the MSE between the actor's mean action on a mirrored observation and
    #: the mirror of its mean action (Mittal et al. 2024); 0: off. Unlike ``symmetry`` it does not double the
    #: batch: the actor alone is evaluated on the mirrored observations.
    mirror_loss: float = 0.0
    #: the exploration noise's ceiling falls from init_noise_std to this std over noise_decay_samples
    #: (start, end) [samples] (rl.training.noise); 0: the std is learned freely (rsl-rl's default)
    final_noise_std: float = 0.0
    noise_decay_samples: tuple[int, int] = (2_000_000, 4_000_000)

    def __post_init__(self) -> None:
        _raise_first(
            _int_problem("--steps (num_steps_per_env)", self.num_steps_per_env, 1, MAX_STEPS_PER_ENV),
            _int_problem("--epochs (num_learning_epochs)", self.num_learning_epochs, 1, 100),
            _int_problem("--mini-batches (num_mini_batches)", self.num_mini_batches, 1, 1024),
            number_problem("clip_param", self.clip_param, 0.0, 10.0, lo_open=True),
            number_problem("gamma", self.gamma, 0.0, 1.0, lo_open=True),
            number_problem("lam", self.lam, 0.0, 1.0),
            number_problem("value_loss_coef", self.value_loss_coef, 0.0, 1e3),
            number_problem("--entropy-coef (entropy_coef)", self.entropy_coef, 0.0, 10.0),
            number_problem("learning_rate", self.learning_rate, 0.0, 1.0, lo_open=True),
            number_problem("max_grad_norm", self.max_grad_norm, 0.0, 1e6, lo_open=True),
            number_problem("--desired-kl (desired_kl)", self.desired_kl, 0.0, 10.0, lo_open=True),
            number_problem("init_noise_std", self.init_noise_std, 0.0, 100.0, lo_open=True),
            number_problem("final_noise_std", self.final_noise_std, 0.0, 100.0),
            number_problem("--mirror-loss (mirror_loss)", self.mirror_loss, 0.0, 100.0),
            _dims_problem("--hidden (actor_hidden)", self.actor_hidden),
            _dims_problem("--hidden (critic_hidden)", self.critic_hidden),
        )
        if self.schedule not in ("adaptive", "fixed"):
            raise ConfigError(f"schedule must be 'adaptive' or 'fixed' (got {self.schedule!r})")
        if self.activation not in ACTIVATIONS:
            raise ConfigError(f"activation must be one of {', '.join(ACTIVATIONS)} (got {self.activation!r})")
        if not isinstance(self.mixed_precision, bool):
            raise ConfigError(f"mixed_precision must be true or false (got {self.mixed_precision!r})")
        if not isinstance(self.symmetry, bool):
            raise ConfigError(f"symmetry must be true or false (got {self.symmetry!r})")
        d = self.noise_decay_samples
        if not (isinstance(d, tuple) and len(d) == 2 and all(isinstance(v, int) and not isinstance(v, bool)
                                                               for v in d) and 0 <= d[0] < d[1]):
            raise ConfigError(f"noise_decay_samples must be two sample counts, start < end (got {d!r})")
        if self.final_noise_std > self.init_noise_std:
            raise ConfigError(f"final_noise_std {self.final_noise_std:g} is above init_noise_std "
                              f"{self.init_noise_std:g}: the schedule only lowers the noise")


@dataclass(frozen=True)
class TrainConfig:
    """A training run.

    ``select``: the policy the run exports (:data:`SELECTIONS`): ``"last"`` (its newest checkpoint) or, for a
    command box, ``"schedule"`` (its later checkpoint that tracks the held-out default schedule best) or ``"box"``
    (the later checkpoint with the fewest falls on that schedule and from 800 starts drawn across the box, then the
    best tracking over both) or ``"gains"`` (as ``"box"``, but after the falls the starts' vx and yaw gains nearest
    the band 0.9-1.1, then the tracking: :mod:`rl.evaluation.selection`). ``select_average`` K >= 2: with a
    selection, the averages of every K consecutive later checkpoints are candidates too (:mod:`rl.runs.average`);
    1 (default): checkpoints only.
    """

    env: EnvConfig = field(default_factory=EnvConfig)
    ppo: PPOConfig = field(default_factory=PPOConfig)
    iterations: int = 300
    save_interval: int = 50
    seed: int = 1
    preset: str = "paper"
    eval_interval: int = 10
    eval_envs: int = VERDICT_ROBOTS
    eval_seconds: float = PERIODIC_SECONDS
    select: str = "last"
    select_average: int = 1

    def __post_init__(self) -> None:
        if not isinstance(self.env, EnvConfig) or not isinstance(self.ppo, PPOConfig):
            raise ConfigError("env and ppo must be EnvConfig and PPOConfig")
        if self.select not in SELECTIONS:
            raise ConfigError(f"select must be one of {', '.join(SELECTIONS)} (got {self.select!r})")
        if self.select != "last" and self.env.commands is None:
            raise ConfigError(f"--select {self.select} chooses among a command-box run's checkpoints: it needs "
                              "--commands")
        if not isinstance(self.preset, str):
            raise ConfigError(f"preset must be a name (got {self.preset!r})")
        _raise_first(
            _int_problem("--select-average (select_average)", self.select_average, 1, MAX_AVERAGE),
            _int_problem("--eval-interval (eval_interval)", self.eval_interval, 1, MAX_ITERATIONS),
            _int_problem("eval_envs", self.eval_envs, 1, 1024),
            number_problem("eval_seconds", self.eval_seconds, 0.0, 600.0, lo_open=True, why="s"),
            _int_problem("--iterations (iterations)", self.iterations, 1, MAX_ITERATIONS),
            _int_problem("--save-interval (save_interval)", self.save_interval, 1, MAX_ITERATIONS),
            _int_problem("--seed (seed)", self.seed, 0, 2**32 - 1),
        )
        if self.select_average > 1 and self.select == "last":
            raise ConfigError("--select-average averages checkpoints among a selection's candidates: it needs "
                              "--select schedule, box or gains")

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["env"]["rewards"] = self.env.rewards.to_dict()
        d["env"]["randomization"] = self.env.randomization.to_dict()
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> TrainConfig:
        """Inverse of :meth:`to_dict`; unknown keys anywhere are errors."""
        _check_known(cls, d)
        _check_known(EnvConfig, d.get("env", {}))
        _check_known(PPOConfig, d.get("ppo", {}))
        env = dict(d.get("env", {}))
        ppo = dict(d.get("ppo", {}))
        for k in ("target", "clock_rate_range"):
            if isinstance(env.get(k), list):
                env[k] = tuple(env[k])
        if isinstance(env.get("commands"), list):
            env["commands"] = tuple(tuple(b) if isinstance(b, list) else b for b in env["commands"])
        if "rewards" in env:
            env["rewards"] = RewardConfig.from_dict(env["rewards"])
        if "randomization" in env:
            env["randomization"] = RandomizationConfig.from_dict(env["randomization"])
        for k in ("actor_hidden", "critic_hidden", "noise_decay_samples"):
            if isinstance(ppo.get(k), list):
                ppo[k] = tuple(ppo[k])
        rest = {k: v for k, v in d.items() if k not in ("env", "ppo")}
        return cls(env=EnvConfig(**env), ppo=PPOConfig(**ppo), **rest)

    def rsl_rl_dict(self) -> dict[str, Any]:
        """The train_cfg dict of rsl-rl-lib 5.x's OnPolicyRunner: what its constructor reads to build PPO and the
        networks (gaitref's own loop, :func:`rl.training.loop.train`, saves checkpoints and checks for NaN
        itself, so the runner's ``save_interval`` and ``check_for_nan``, read only by its ``learn``, are left out)."""
        p = self.ppo
        return {
            "num_steps_per_env": p.num_steps_per_env,
            "obs_groups": {"actor": ["policy"], "critic": ["critic"]},
            "algorithm": {
                "class_name": "PPO", "num_learning_epochs": p.num_learning_epochs,
                "num_mini_batches": p.num_mini_batches, "clip_param": p.clip_param, "gamma": p.gamma, "lam": p.lam,
                "value_loss_coef": p.value_loss_coef, "entropy_coef": p.entropy_coef,
                "learning_rate": p.learning_rate, "max_grad_norm": p.max_grad_norm, "schedule": p.schedule,
                "desired_kl": p.desired_kl, "use_mixed_precision": p.mixed_precision,
                **({"symmetry_cfg": {"use_data_augmentation": p.symmetry, "use_mirror_loss": p.mirror_loss > 0,
                                     "mirror_loss_coeff": p.mirror_loss,
                                     "data_augmentation_func": "rl.env.symmetry:mirror_batch"}}
                   if p.symmetry or p.mirror_loss > 0 else {}),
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
