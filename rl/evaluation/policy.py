"""Deterministic evaluation of a trained run: the walking criterion of :mod:`rl.evaluation.rollout` on its target."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

import torch

from gaitref.authoring.reference import Reference
from gaitref.defaults import VERDICT_ROBOTS, VERDICT_SECONDS
from gaitref.errors import GaitrefError
from gaitref.robot import Robot
from gaitref.simulation.scene import PhysicsConfig
from gaitref.validate import number_problem
from rl.config import EnvConfig, TrainConfig
from rl.env.mimic import MimicEnv
from rl.env.randomization import RandomizationConfig
from rl.evaluation.rollout import WalkReport, evaluate_walking
from rl.runs.folder import load_checkpoint, load_run_config, restore_latest, run_command_box, run_physics
from rl.training.runner import make_runner

#: Longest evaluation [s].
MAX_EVAL_S = 600.0


def check_seconds(seconds: float) -> float:
    """``seconds`` if it is a finite evaluation length in (0, MAX_EVAL_S]; else a GaitrefError saying why."""
    problem = number_problem("--seconds", seconds, 0.0, MAX_EVAL_S, lo_open=True, why="s")
    if problem:
        raise GaitrefError(problem)
    return float(seconds)


def load_runner(run: Path, env: MimicEnv, cfg: TrainConfig, checkpoint: Path | None = None) -> Any:
    """rsl-rl's runner for ``env`` with ``run``'s newest usable checkpoint (or ``checkpoint``) loaded with
    ``weights_only=True``, in eval mode (its ``alg.critic`` too)."""
    runner = make_runner(env, cfg)
    if checkpoint is None:
        restore_latest(Path(run), runner.alg)
    else:
        load_checkpoint(Path(checkpoint), runner.alg)
    runner.alg.eval_mode()
    return runner


def load_policy(run: Path, env: MimicEnv, cfg: TrainConfig, checkpoint: Path | None = None
                ) -> Callable[[Any], torch.Tensor]:
    """The deterministic actor of ``run``'s newest usable checkpoint (or of ``checkpoint``), loaded with
    ``weights_only=True``.

    The checkpoint (not the exported TorchScript ``policy.pt``) is read so that evaluation never
    runs code from a file and also works on an interrupted run.
    """
    actor = load_runner(run, env, cfg, checkpoint).alg.get_policy()
    actor.eval()
    return actor


def evaluation_env_config(env: EnvConfig, envs: int, seconds: float,
                          randomization: RandomizationConfig | None = None) -> EnvConfig:
    """A run's environment settings for a deterministic evaluation: ``envs`` robots, episodes longer than
    ``seconds``, no random initial episode length, a steered clock starting at ``clock_start_rate`` (a trained
    run's: its critic's choice, :func:`rl.runs.folder.load_run_config`), and ``randomization`` (default none:
    nominal physics)."""
    return replace(env, num_envs=envs, episode_s=seconds + 1.0, random_initial_episode_length=False,
                   clock_random_start=False, randomization=randomization or RandomizationConfig())


def evaluation_env(robot: Robot, source: Any, run: Path, envs: int, seconds: float, checkpoint: Path | None = None,
                   physics: PhysicsConfig | None = None) -> tuple[MimicEnv, Any, TrainConfig]:
    """The run's environment for a deterministic evaluation (``envs`` robots, episodes longer than ``seconds``,
    nominal physics: the criterion is judged without randomisation), its policy (newest checkpoint, or
    ``checkpoint``), and its config. ``physics``: instead of the run's physics (e.g. ``gaitref play``'s
    :data:`gaitref.deploy.player.SIM_TO_SIM_PHYSICS`)."""

    saved = load_run_config(Path(run))
    cfg = TrainConfig.from_dict(saved["train"])
    env = MimicEnv(robot, source, evaluation_env_config(cfg.env, envs, seconds), seed=cfg.seed,
                   physics=physics or run_physics(saved))
    return env, load_policy(run, env, cfg, checkpoint), cfg


def evaluate(robot: Robot, ref: Reference, run: Path, seconds: float = VERDICT_SECONDS, *, envs: int = VERDICT_ROBOTS,
             frame_callback: Callable[[MimicEnv, int], None] | None = None,
             physics: PhysicsConfig | None = None) -> WalkReport:
    """Run the run's policy deterministically in ``envs`` robots for ``seconds``, as training's evaluations do
    (in the run's physics, or ``physics``: see :func:`evaluation_env`)."""
    check_seconds(seconds)
    env, policy, cfg = evaluation_env(robot, ref, run, envs, seconds, physics=physics)
    return evaluate_walking(env, policy, seconds, seed=cfg.seed, frame_callback=frame_callback)


def evaluate_box(robot: Robot, lib: Any, run: Path, schedule: list | None = None, *, envs: int = VERDICT_ROBOTS,
                 map_counts: tuple[int, int, int] | None = None, map_robots: int = 4,
                 checkpoint: Path | None = None, with_noise: bool = False,
                 box: tuple | None = None) -> tuple[Any, Any]:
    """A command-box run over a schedule (default: :func:`rl.evaluation.box.default_schedule` of its box) and,
    with ``map_counts``, over a grid of its box; returns (ScheduleReport, MapReport or None). ``box`` (per axis
    (lo, hi), :func:`rl.env.commands.parse_box`) evaluates on that box instead of the one the run trained on,
    e.g. a run trained on a wider box measured on the narrower one it is judged by. The policy is the
    run's newest checkpoint, or ``checkpoint``; its mean action, or with ``with_noise`` sampled with its
    exploration noise as training collects (``torch``'s global generator: seed it for a repeatable draw)."""
    from rl.evaluation.box import command_grid, default_schedule, evaluate_map, evaluate_schedule

    trained = run_command_box(run)
    if trained is None:
        raise GaitrefError(f"{run} was trained on one reference, not a command box: use gaitref eval without "
                           "--schedule / --map (or gaitref play --schedule)")
    box = box or trained
    schedule = schedule or default_schedule(box)
    env, policy, _ = evaluation_env(robot, lib, run, envs, sum(s.seconds for s in schedule), checkpoint)
    rep = evaluate_schedule(env, sampled(policy) if with_noise else policy, schedule)
    grid_rep = None
    if map_counts is not None:
        commands = command_grid(box, map_counts)
        env, policy, _ = evaluation_env(robot, lib, run, len(commands) * map_robots, 6.0, checkpoint)
        grid_rep = evaluate_map(env, sampled(policy) if with_noise else policy, commands)
    return rep, grid_rep


def sampled(actor: Any) -> Callable[[Any], torch.Tensor]:
    """``actor`` (a loaded run's policy, :func:`load_policy`) sampled with its exploration noise (mean + std *
    N(0, 1), ``torch``'s global generator), as PPO collects its samples; the evaluations run its mean."""
    return lambda obs: actor(obs, stochastic_output=True)


class EnvRecorder:
    """A ``frame_callback`` for the evaluations here: renders the first robot of the environment into a video
    (:class:`gaitref.simulation.video.VideoRecorder`, made at the first frame, when the scene is known)."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self.recorder: Any = None

    def __call__(self, env: MimicEnv, k: int) -> None:
        import mujoco

        from gaitref.simulation.video import VideoRecorder

        if self.recorder is None:
            self.recorder = VideoRecorder(env.model, self.path, env.dt)
        data = env.batch.get_data(0)  # the state only: compute kinematics for the renderer
        mujoco.mj_forward(env.model, data)
        self.recorder(env.model, data, k)

    @property
    def fps(self) -> int:
        return self.recorder.fps

    def finish(self) -> list[Any]:
        """The frames rendered (the renderer released)."""
        if self.recorder is None:
            raise GaitrefError("no video frames were rendered")
        return self.recorder.finish()
