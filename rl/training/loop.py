"""PPO training of an AdaMimic walking policy with rsl-rl-lib's OnPolicyRunner.

The runner builds PPO + GAE and the actor-critic from :meth:`rl.config.TrainConfig.rsl_rl_dict`;
the loop below is the runner's own ``learn`` loop (act, step, process, returns, update) with
gaitref's book-keeping around it: a progress bar, a CSV and TensorBoard log per iteration,
checkpoints, a clean Ctrl-C, resume, NaN checks that name where the NaN appeared, and the
final policy exported as TorchScript and ONNX with metadata.

Run folder layout::

    RUN/config.json          resolved TrainConfig + robot, reference hash, observation layout
    RUN/progress.csv         one row per iteration (see COLUMNS)
    RUN/tb/                  TensorBoard event files
    RUN/checkpoints/model_<it>.pt
    RUN/policy.pt, RUN/policy.onnx, RUN/policy.json   the exported policy and its metadata
    RUN/library.npz          a command-box run's gait library (the player needs it beside policy.json)
"""

from __future__ import annotations

import contextlib
import copy
import csv
import io
import json
import logging
import math
import os
import re
import shutil
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import torch

from gaitref.atomic import atomic_output, check_creatable_folder, new_folder, write_json_atomic, write_text_atomic
from gaitref.authoring.library import GaitLibrary
from gaitref.authoring.reference import Reference
from gaitref.errors import GaitrefError
from gaitref.robot import Robot
from rl.config import TrainConfig
from rl.env.curriculum import TargetCurriculum
from rl.env.mimic import MimicEnv
from rl.env.randomization import RandomizationConfig
from rl.evaluation.rollout import WalkCriterion, WalkReport, evaluate_walking

COLUMNS = (
    "iteration", "samples", "wall_s", "samples_per_s", "performance", "imitation", "omega_mean",
    "performance_step", "imitation_step", "episode_length_s", "fall_fraction", "vx", "vy", "wz", "episodes",
    "value_loss", "surrogate_loss", "entropy", "learning_rate", "action_std", "collect_s", "learn_s",
)
#: Columns of the periodic deterministic evaluation (empty on rows without one); ``walks`` is 1 or 0.
EVAL_COLUMNS = (
    "eval_vx", "eval_vy", "eval_wz", "eval_falls", "eval_step_hz", "eval_clearance_m", "eval_double_support",
    "eval_imitation_rms", "walks",
)
#: Columns of the target curriculum (``EnvConfig.target_curriculum``): its progress in [0, 1] and the command
#: the training environments had in the iteration.
CURRICULUM_COLUMNS = ("curriculum_progress", "command_vx", "command_vy", "command_wz")


def progress_columns(cfg: TrainConfig) -> tuple[str, ...]:
    """The columns of ``progress.csv`` for a config: fixed ones, evaluation, then each reward term's mean
    episode sum (``term_<group>_<term>``)."""
    from rl.rewards.terms import GROUPS

    terms = tuple(f"term_{g}_{t}" for g in GROUPS for t in getattr(cfg.env.rewards, g))
    curriculum = CURRICULUM_COLUMNS if cfg.env.target_curriculum else ()
    return COLUMNS + EVAL_COLUMNS + curriculum + terms


class TrainingError(GaitrefError):
    """Training cannot go on (NaN, bad run folder, ...)."""


class Interrupted(GaitrefError):
    """Training stopped by Ctrl-C or SIGTERM; ``checkpoint`` is the newest checkpoint (None if nothing was saved)."""

    interrupted = True

    def __init__(self, message: str, checkpoint: Path | None) -> None:
        super().__init__(message)
        self.checkpoint = checkpoint


def _check_finite(obs: Any, rewards: torch.Tensor, env: MimicEnv, it: int, step: int) -> None:
    for group, layout in (("policy", env.layout.actor), ("critic", env.layout.critic)):
        x = obs[group]
        bad = ~torch.isfinite(x)
        if bad.any():
            e, col = (int(v) for v in torch.nonzero(bad)[0])
            name, start = layout[0][0], 0
            for block, size in layout:
                if col < start + size:
                    name = block
                    break
                start += size
            raise TrainingError(f"NaN/inf in observation group {group!r}, block {name!r} (column {col}), "
                                f"environment {e}, iteration {it}, step {step}: the simulation diverged or an "
                                "observation is computed wrongly")
    bad = ~torch.isfinite(rewards)
    if bad.any():
        raise TrainingError(f"NaN/inf reward in environment {int(torch.nonzero(bad)[0, 0])}, iteration {it}, "
                            f"step {step}: a reward term is computed wrongly")


# -- checkpoints -------------------------------------------------------------------------------
# model_<N>.pt holds the state after iteration N completed ("iter": N); a resumed run starts at
# N + 1. Files are written to a temporary and renamed, and read with torch.load(weights_only=True):
# tensors, numbers, strings and containers only, never arbitrary pickled objects.
_CHECKPOINT_NAME = re.compile(r"model_(\d+)\.pt")
_CHECKPOINT_KEYS = ("actor_state_dict", "critic_state_dict", "optimizer_state_dict", "iter")


def checkpoints(run: Path) -> list[tuple[int, Path]]:
    """``(iteration, path)`` of every ``checkpoints/model_<N>.pt`` in ``run``, newest first (other names ignored)."""
    folder = Path(run) / "checkpoints"
    found = []
    for p in folder.glob("model_*.pt") if folder.is_dir() else ():
        m = _CHECKPOINT_NAME.fullmatch(p.name)
        if m and p.is_file():
            found.append((int(m.group(1)), p))
    return sorted(found, reverse=True)


def save_checkpoint(state: dict[str, Any], iteration: int, run: Path) -> Path:
    """Write ``state`` (PPO's state dicts) as ``checkpoints/model_<iteration>.pt``, atomically."""
    path = Path(run) / "checkpoints" / f"model_{iteration}.pt"
    with atomic_output(path) as tmp, tmp.open("wb") as f:
        torch.save({**state, "iter": int(iteration)}, f)
        f.flush()
        os.fsync(f.fileno())
    return path


def read_checkpoint(path: Path) -> dict[str, Any]:
    """Load a checkpoint safely (``weights_only=True``) and check its layout; raises TrainingError."""
    try:
        d = torch.load(path, weights_only=True, map_location="cpu")
    except Exception as e:  # noqa: BLE001 - truncated, corrupt or crafted files fail in many ways
        raise TrainingError(f"{path.name} is unreadable ({e.__class__.__name__}: {' '.join(str(e).split())[:120]})"
                            ) from e
    if not isinstance(d, dict) or any(k not in d for k in _CHECKPOINT_KEYS):
        raise TrainingError(f"{path.name} is not a gaitref checkpoint (keys {sorted(d) if isinstance(d, dict) else d})")
    if not isinstance(d["iter"], int) or isinstance(d["iter"], bool) or d["iter"] < 0:
        raise TrainingError(f"{path.name}: iteration {d['iter']!r} is not a whole number")
    return d


def load_checkpoint(path: Path, alg: Any, iteration: int | None = None) -> int:
    """Load checkpoint ``path`` into ``alg`` (strictly: every tensor must fit); with ``iteration``, the file must
    hold that iteration. Returns the checkpoint's iteration; raises TrainingError naming the file."""
    d = read_checkpoint(path)
    if iteration is not None and d["iter"] != iteration:
        raise TrainingError(f"{path.name} says it holds iteration {d['iter']}")
    try:
        alg.load(d, None, strict=True)
    except (RuntimeError, KeyError, TypeError, ValueError) as e:
        raise TrainingError(f"{path.name} does not fit this run: {' '.join(str(e).split())[:160]}") from e
    return d["iter"]


def restore_latest(run: Path, alg: Any) -> tuple[int, Path, list[str]]:
    """Load the newest checkpoint of ``run`` that reads and fits ``alg``; returns (iteration, path, skipped).

    ``skipped`` says which newer files were passed over and why. Raises TrainingError if none loads.
    """
    skipped: list[str] = []
    for it, path in checkpoints(run):
        try:
            load_checkpoint(path, alg, it)
        except TrainingError as e:
            skipped.append(" ".join(str(e).split())[:200])
            continue
        return it, path, skipped
    why = f" ({'; '.join(skipped)})" if skipped else ""
    raise TrainingError(f"{run}: no usable checkpoint in {Path(run) / 'checkpoints'}{why}")


def load_run_config(run: Path) -> dict[str, Any]:
    """The run's ``config.json``, with its ``train`` section validated (a :class:`TrainConfig` builds from it)."""
    run = Path(run)
    if not run.is_dir():
        raise TrainingError(f"{run} is not a training run folder" + (" (it is a file)" if run.exists() else ""))
    path = run / "config.json"
    try:
        d = json.loads(path.read_text())
    except FileNotFoundError as e:
        raise TrainingError(f"{run} is not a training run (no config.json)") from e
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, RecursionError) as e:
        raise TrainingError(f"cannot read {path}: {' '.join(str(e).split())}") from e
    if not isinstance(d, dict) or not isinstance(d.get("train"), dict):
        raise TrainingError(f"{path} has no 'train' section: not a gaitref run, or damaged")
    try:
        TrainConfig.from_dict(d["train"])
    except (GaitrefError, TypeError) as e:
        raise TrainingError(f"{path}: invalid training settings: {e}") from e
    return d


def _truncate_progress(path: Path, last_iteration: int, fieldnames: tuple[str, ...]) -> dict[str, str] | None:
    """Keep only the well-formed rows of ``progress.csv`` up to ``last_iteration`` (rows past the checkpoint
    were lost with the state that produced them); returns the last row kept."""
    if not path.exists():
        return None
    try:
        rows = list(csv.DictReader(path.open(newline="")))
    except (OSError, csv.Error, UnicodeDecodeError):
        rows = []
    keep = []
    for r in rows:
        try:
            if None not in r and None not in r.values() and int(r["iteration"]) <= last_iteration:
                keep.append(r)
        except (KeyError, TypeError, ValueError):
            continue
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=fieldnames, extrasaction="ignore")
    w.writeheader()
    w.writerows(keep)
    write_text_atomic(path, buf.getvalue())
    return keep[-1] if keep else None


def make_runner(env: MimicEnv, cfg: TrainConfig):
    from rsl_rl.runners import OnPolicyRunner

    with contextlib.redirect_stdout(io.StringIO()):  # the runner prints its networks
        return OnPolicyRunner(env, cfg.rsl_rl_dict(), log_dir=None, device="cpu")


def policy_metadata(robot: Robot, ref: Reference | GaitLibrary, env: MimicEnv, cfg: TrainConfig) -> dict[str, Any]:
    """``policy.json``: what a controller needs to run the policy without gaitref's training code."""
    meta = {
        "robot": robot.name, "model_hash": robot.model_hash, "reference_hash": ref.meta.get("content_hash"),
        "joint_names": list(robot.joint_names), "q_nominal": robot.q_nominal.tolist(),
        "action_scale": cfg.env.action_scale, "action_offset": cfg.env.action_offset,
        "action": ("joint target = q_nominal + action_scale * action [rad]" if cfg.env.action_offset == "nominal"
                   else "joint target = reference_cycle_joint_pos[i] + action_scale * action [rad], i = the frame "
                        "of the current phase"),
        "phase": "observation phase = (sin, cos)(2 pi i / reference_cycle_frames), i advancing one frame per step",
        "control_rate_hz": 1.0 / env.dt, "pd_rate_hz": 1.0 / env.physics.timestep,
        "training_physics": asdict(env.physics),
        "observation": {"actor": [list(b) for b in env.layout.actor], "critic": [list(b) for b in env.layout.critic]},
        "target": list(cfg.env.target), "weighting": cfg.env.weighting,
        "reference_cycle_frames": env.fpc,
        "gait": {"step_period_s": env.step_period_s, "swing_height_m": env.swing_height_m,
                 "imitated_step_period_s": env.imitated_step_period_s},
        "imitated_joints": [int(i) for i in env.imitated],
    }
    if env.library is not None:  # the offsets depend on the command: the controller needs the library
        meta["library"] = {"content_hash": ref.meta.get("content_hash"),
                           "commands": [list(b) for b in cfg.env.commands]}
        if cfg.env.action_offset == "reference":
            meta["action"] = ("joint target = the gait library's joint_pos blended at the command "
                              "(gaitref.authoring.library.GaitLibrary.at), frame i + action_scale * action [rad]")
        return meta
    return {
        **meta,
        "reference_cycle_joint_pos": env.cycle_q.tolist(),
        # training's reference state initialisation, per cycle frame (base-heading frame velocities)
        "reference_cycle_state": {
            "base_height_m": env._init_qpos[:, 2].tolist(),
            "base_lin_vel": env._init_qvel[:, 0:3].tolist(),
            "base_ang_vel": env._init_qvel[:, 3:6].tolist(),
            "joint_vel": env._init_qvel[:, env.index.dof].tolist(),
        },
    }


#: Longest wall-clock budget of ``--minutes``: a week.
MAX_MINUTES = 7 * 24 * 60


def check_minutes(minutes: float | None) -> float | None:
    """``minutes`` if it is None or a finite budget in (0, MAX_MINUTES]; else a TrainingError."""
    if minutes is not None and not (math.isfinite(minutes) and 0 < minutes <= MAX_MINUTES):
        raise TrainingError(f"--minutes must be a number of minutes in (0, {MAX_MINUTES}] (got {minutes})")
    return minutes


def train(robot: Robot, ref: Reference | GaitLibrary, cfg: TrainConfig, run: Path, *, resume: bool = False,
          reference_path: Path | None = None,
          on_iteration: Callable[[dict[str, float], int, int], bool | None] | None = None,
          notify: Callable[[str], None] | None = None, minutes: float | None = None,
          until_walks: bool = False, threads: int = 0) -> Path:
    """Train for ``cfg.iterations`` iterations into ``run``; with ``resume``, continue the run there.

    Every ``cfg.eval_interval`` iterations (and at the end) the policy is evaluated
    deterministically by :func:`rl.evaluation.rollout.evaluate_walking`; the first evaluation that walks is
    confirmed at once by a second one from other phases, and the pair's time and samples are the
    run's time-to-walk (``walking.json``). Training stops after ``cfg.iterations``, after
    ``minutes`` of wall time (counted over all sessions of the run), at the first confirmed walk
    with ``until_walks``, or when ``on_iteration(row, done, total)`` (called after every
    iteration) returns True; it then saves and exports. ``notify(text)`` receives messages for
    the user (which checkpoint a resume starts from, evaluations, which files it skipped).

    Interrupt and failure semantics (``docs/reliability.md``): a Ctrl-C (KeyboardInterrupt) saves
    the state after the last *completed* iteration and raises :class:`Interrupted`; a fresh run
    interrupted or failing before any checkpoint exists leaves no run folder behind.
    ``threads``: torch threads (0: one per CPU; MuJoCo's are ``cfg.env.threads``). Returns the run folder.
    """
    run = Path(run)
    say = notify or (lambda _text: None)
    if resume:
        if not run.is_dir():
            raise TrainingError(f"cannot resume {run}: no such run folder")
    elif run.exists() and (not run.is_dir() or any(run.iterdir())):
        what = "is a file" if not run.is_dir() else "exists and is not empty"
        raise TrainingError(f"run folder {run} {what}: choose another --out or --resume it")
    torch.manual_seed(cfg.seed)
    torch.set_num_threads(threads or max(1, os.cpu_count() or 1))
    check_minutes(minutes)
    physics = None
    if resume:
        from rl.evaluation.policy import run_physics

        physics = run_physics(load_run_config(run))
    env = MimicEnv(robot, ref, cfg.env, seed=cfg.seed, physics=physics)
    eval_env = MimicEnv(robot, ref, replace(cfg.env, num_envs=cfg.eval_envs, episode_s=cfg.eval_seconds + 1.0,
                                            random_initial_episode_length=False,
                                            randomization=RandomizationConfig()),  # nominal physics
                        seed=cfg.seed + 1,
                        physics=env.physics)
    if env.imitated_step_period_s != env.step_period_s:
        g = env.ref.gait
        say(f"imitating the reference re-made with quicker steps for the target (cadence \"target\", rl.env.cadence): "
            f"step period {env.step_period_s:.2f} -> {g.step_period:.2f} s, {1 / env.step_period_s:.2f} -> "
            f"{1 / g.step_period:.2f} steps/s, vx {g.vx:+.2f} m/s")
    runner = make_runner(env, cfg)
    alg = runner.alg
    meta = policy_metadata(robot, ref, env, cfg)
    csv_path = run / "progress.csv"
    prior_wall_s, walked, progress = 0.0, None, 0.0
    if resume:
        last, ckpt, skipped = restore_latest(run, alg)
        for why in skipped:
            say(f"skipped {why}")
        say(f"resuming from {ckpt.name} (iteration {last})")
        kept = _truncate_progress(csv_path, last, progress_columns(cfg))
        try:
            prior_wall_s = float((kept or {}).get("wall_s") or 0.0)
            progress = float((kept or {}).get("curriculum_progress") or 0.0)
            earlier = json.loads((run / "walking.json").read_text())["time_to_walk"]
            walked = earlier if earlier["iteration"] <= last else None  # a walk past the checkpoint was lost
        except (OSError, ValueError, KeyError, TypeError):
            pass
        start_it = last + 1
    else:
        check_creatable_folder(run, what="run folder")  # the parent exists and is writable
        start_it = 0
    stop = _StopRule(minutes=minutes, until_walks=until_walks, prior_wall_s=prior_wall_s, walked=walked)
    curriculum = None
    if cfg.env.target_curriculum:
        g = env.ref.gait
        curriculum = (TargetCurriculum(start=(g.vx, g.vy, g.wz), target=cfg.env.target,
                                       lead=cfg.env.target_curriculum_lead), progress)
        say(f"target curriculum (rl.env.curriculum): commands from the reference's ({g.vx:+.2f}, {g.vy:+.2f}, "
            f"{g.wz:+.2f}) to the target, {progress:.0%} of the way now")
    # a fresh run that fails or is interrupted before its first checkpoint leaves no run folder behind
    with contextlib.nullcontext() if resume else new_folder(run, holds_work=lambda r: bool(checkpoints(r))):
        if not resume:
            (run / "checkpoints").mkdir(parents=True, exist_ok=True)
            ref_file = str(Path(reference_path).resolve()) if reference_path is not None else None
            write_text_atomic(run / "config.json", json.dumps(
                {"train": cfg.to_dict(), "physics": meta["training_physics"], "reference_path": ref_file,
                 **{k: v for k, v in meta.items() if k != "training_physics"}}, indent=2))
            if isinstance(ref, GaitLibrary):  # the policy's offsets need it: it travels with the run (and player)
                from gaitref.authoring import library

                library.save(ref, run / "library.npz")
        return _learn(env, eval_env, runner, cfg, run, start_it, meta, on_iteration, stop, say, curriculum)


@dataclass
class _StopRule:
    """When training stops besides its iteration count (see :func:`train`)."""

    minutes: float | None
    until_walks: bool
    prior_wall_s: float  # wall time of the run's earlier sessions [s]
    walked: dict[str, Any] | None = None  # the confirmed first walk, once there is one

    def out_of_time(self, wall_s: float) -> bool:
        return self.minutes is not None and wall_s >= self.minutes * 60.0


def _eval_row(rep: WalkReport) -> dict[str, float]:
    a = rep.achieved
    return {"eval_vx": a[0], "eval_vy": a[1], "eval_wz": a[2], "eval_falls": rep.falls,
            "eval_step_hz": rep.step_frequency_hz, "eval_clearance_m": rep.swing_clearance_m,
            "eval_double_support": rep.double_support_fraction, "eval_imitation_rms": rep.imitation_rms_rad,
            "walks": int(rep.walks)}


def _learn(env: MimicEnv, eval_env: MimicEnv, runner: Any, cfg: TrainConfig, run: Path, start_it: int,
           meta: dict[str, Any], on_iteration: Callable[[dict[str, float], int, int], bool | None] | None,
           stop: _StopRule, say: Callable[[str], None],
           curriculum: tuple[TargetCurriculum, float] | None = None) -> Path:
    """The PPO loop of rsl-rl-lib 5.5's ``OnPolicyRunner.learn`` (act, step, process, returns, update)
    with gaitref's book-keeping: CSV and TensorBoard rows, evaluations, checkpoints, Ctrl-C, NaN checks;
    with ``curriculum`` (the curriculum, its progress), the training command follows it (:mod:`rl.env.curriculum`)."""
    from torch.utils.tensorboard import SummaryWriter

    alg = runner.alg
    writer = SummaryWriter(str(run / "tb"), purge_step=start_it if start_it else None)
    csv_path = run / "progress.csv"
    columns = progress_columns(cfg)
    new_csv = not csv_path.exists() or csv_path.stat().st_size == 0
    fcsv = csv_path.open("a", newline="")
    w = csv.DictWriter(fcsv, fieldnames=columns)
    if new_csv:
        w.writeheader()
    samples_per_it = cfg.env.num_envs * cfg.ppo.num_steps_per_env
    total = start_it + cfg.iterations
    prior_samples = start_it * samples_per_it
    t_start = time.perf_counter() - stop.prior_wall_s
    actor = alg.get_policy()

    def evaluate(seed: int) -> WalkReport:
        alg.eval_mode()
        try:
            return evaluate_walking(eval_env, actor, cfg.eval_seconds, seed=seed)
        finally:
            alg.train_mode()

    last = {"performance": 0.0, "imitation": 0.0, "episode_length_s": 0.0, "fall_fraction": 0.0,
            "vx": 0.0, "vy": 0.0, "wz": 0.0}
    completed: tuple[int, dict[str, Any] | None] = (start_it - 1, None)  # last finished iteration, its state
    saved_it = start_it - 1  # newest iteration on disk
    cur, progress = curriculum if curriculum is not None else (None, 0.0)
    if cur is not None:
        env.hold_commands(cur.command(progress))
    obs = env.get_observations()
    _check_finite(obs, torch.zeros(env.num_envs), env, start_it, -1)
    alg.train_mode()
    try:
        for it in range(start_it, total):
            if it > start_it and (stop.out_of_time(time.perf_counter() - t_start) or
                                  (stop.until_walks and stop.walked is not None)):
                break
            t0 = time.perf_counter()
            with torch.inference_mode():
                for step in range(cfg.ppo.num_steps_per_env):
                    actions = alg.act(obs)
                    obs, rewards, dones, extras = env.step(actions)
                    _check_finite(obs, rewards, env, it, step)
                    alg.process_env_step(obs, rewards, dones, extras)
                collect = time.perf_counter() - t0
                t1 = time.perf_counter()
                alg.compute_returns(obs)
            losses = alg.update()
            learn = time.perf_counter() - t1
            for name, val in losses.items():
                if not math.isfinite(float(val)):
                    raise TrainingError(f"PPO {name} loss became {val} at iteration {it}: the learning diverged "
                                        "(try a lower learning rate)")
            eps = env.pop_finished()
            steps = env.pop_step_means()
            if eps:
                last = {"performance": float(eps["performance"].mean()), "imitation": float(eps["imitation"].mean()),
                        "episode_length_s": float(eps["episode_length_s"].mean()),
                        "fall_fraction": float(eps["fell"].mean()), "vx": float(eps["vx"].mean()),
                        "vy": float(eps["vy"].mean()), "wz": float(eps["wz"].mean())}
            row = {
                "iteration": it, "samples": prior_samples + (it - start_it + 1) * samples_per_it,
                "wall_s": time.perf_counter() - t_start, "samples_per_s": samples_per_it / (collect + learn),
                **last, "omega_mean": steps["omega"], "performance_step": steps["performance"],
                "imitation_step": steps["imitation"], "episodes": len(eps.get("performance", ())),
                "value_loss": float(losses.get("value", losses.get("value_function", float("nan")))),
                "surrogate_loss": float(losses.get("surrogate", float("nan"))),
                "entropy": float(losses.get("entropy", float("nan"))), "learning_rate": float(alg.learning_rate),
                "action_std": float(alg.get_policy().output_std.detach().mean()),
                "collect_s": collect, "learn_s": learn,
                **{f"term_{k.replace('/', '_')}": float(eps[f"term/{k}"].mean()) if eps else ""
                   for k in env.term_names},
            }
            if cur is not None:  # the command of this iteration, then the next one's
                row.update(zip(CURRICULUM_COLUMNS[1:], (float(c) for c in env.command), strict=True))
                advanced = cur.advance(progress, (steps["vx"], steps["vy"], steps["wz"]))
                if advanced != progress:
                    env.hold_commands(cur.command(advanced))
                    obs = env.get_observations()
                progress = row["curriculum_progress"] = advanced
            final = it == total - 1 or stop.out_of_time(row["wall_s"])
            if (it + 1) % cfg.eval_interval == 0 or final:
                rep = evaluate(cfg.seed + it)
                if rep.walks and stop.walked is None:  # confirm at once, from other phases
                    confirm = evaluate(cfg.seed + it + 1_000_003)
                    if confirm.walks:
                        stop.walked = {"iteration": it, "samples": row["samples"],
                                       "wall_s": time.perf_counter() - t_start, "report": rep.to_dict(),
                                       "confirmation": confirm.to_dict()}
                        write_json_atomic(run / "walking.json",
                                          {"time_to_walk": stop.walked, "criterion": asdict(WalkCriterion())})
                        say(f"walks at iteration {it} ({stop.walked['wall_s']:.0f} s, {row['samples']} samples)")
                row.update(_eval_row(rep))
                row["wall_s"] = time.perf_counter() - t_start
            state = copy.deepcopy(alg.save())
            w.writerow(row)
            fcsv.flush()
            completed = (it, state)  # one assignment: an interrupt sees the old or the new pair, never a mix
            for k, v in row.items():
                if k not in ("iteration", "samples", "collect_s", "learn_s") and v != "":
                    writer.add_scalar(f"gaitref/{k}" if not k.startswith("term_") else f"reward_terms/{k[5:]}",
                                      float(v), it)
            if it % cfg.save_interval == 0:
                save_checkpoint(state, it, run)
                saved_it = it
            if on_iteration is not None and on_iteration(row, it - start_it + 1, cfg.iterations):
                break
    except KeyboardInterrupt:
        fcsv.close()
        writer.close()
        done_it, state = completed
        if state is not None and done_it > saved_it:
            save_checkpoint(state, done_it, run)
            saved_it = done_it
        found = checkpoints(run)
        if not found:
            raise Interrupted("interrupted before the first iteration completed: nothing to keep, run folder "
                              "removed", None) from None
        _truncate_progress(csv_path, saved_it, columns)
        ck = found[0][1]
        raise Interrupted(f"interrupted; iterations up to {found[0][0]} are saved in {ck}; continue with "
                          f"--resume {run}", ck) from None
    fcsv.close()
    writer.close()
    done_it, state = completed
    if state is not None and done_it > saved_it:
        save_checkpoint(state, done_it, run)
    export_policy(runner, run, meta)
    return run


def export_checkpoint(robot: Robot, ref: Reference, run: Path, *, threads: int = 0) -> Path:
    """Export the newest checkpoint of ``run`` as its policy (for a run stopped between its last
    checkpoint and its export); returns the checkpoint exported."""
    from rl.evaluation.policy import run_physics

    saved = load_run_config(run)
    cfg = TrainConfig.from_dict(saved["train"])
    torch.set_num_threads(threads or max(1, os.cpu_count() or 1))
    env = MimicEnv(robot, ref, replace(cfg.env, num_envs=1), seed=cfg.seed, physics=run_physics(saved))
    runner = make_runner(env, cfg)
    _, ckpt, _ = restore_latest(run, runner.alg)
    export_policy(runner, run, policy_metadata(robot, ref, env, cfg))
    return ckpt


def _export_onnx(policy: Any, path: Path) -> None:
    """rsl-rl's ONNX view of ``policy`` (``as_onnx()``: input ``obs``, output ``actions``, the normaliser
    folded in) as one self-contained ONNX file, opset 18.

    rsl-rl's own ``export_policy_to_onnx`` takes torch's dynamo exporter, about 5 s for these small MLPs
    here; the TorchScript-based exporter writes the same graph in a few milliseconds
    (``tests/test_player.py`` checks the ONNX actions against the torch actor's). It is deprecated in torch
    2.13, so the dynamo exporter remains the fallback."""
    import warnings

    model = policy.as_onnx()
    model.to("cpu")
    model.eval()
    args = dict(export_params=True, opset_version=18, input_names=model.input_names,
                output_names=model.output_names)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            torch.onnx.export(model, model.get_dummy_inputs(), str(path), dynamo=False, **args)
    except Exception:  # noqa: BLE001 - the legacy exporter is gone or failed: the slow, supported one
        onnx_log = logging.getLogger("torch.onnx")
        level = onnx_log.level
        onnx_log.setLevel(logging.ERROR)  # the exporter warns about torchvision ops this policy does not use
        try:
            with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
                torch.onnx.export(model, model.get_dummy_inputs(), str(path), **args)
        finally:
            onnx_log.setLevel(level)
        import onnx

        single = path.with_name(path.stem + "_single.onnx")  # the dynamo exporter may split weights off
        onnx.save_model(onnx.load(str(path)), str(single), save_as_external_data=False)
        os.replace(single, path)
        path.with_name(path.name + ".data").unlink(missing_ok=True)


def export_policy(runner: Any, run: Path, meta: dict[str, Any]) -> None:
    """TorchScript ``policy.pt``, ONNX ``policy.onnx`` (input ``obs``, output ``actions``) and ``policy.json``."""
    tmp = run / ".export"
    shutil.rmtree(tmp, ignore_errors=True)
    runner.export_policy_to_jit(str(tmp), "policy.pt")
    _export_onnx(runner.alg.get_policy(), tmp / "policy.onnx")
    (tmp / "policy.json").write_text(json.dumps(meta, indent=2))
    for name in ("policy.pt", "policy.onnx", "policy.json"):
        os.replace(tmp / name, run / name)
    shutil.rmtree(tmp, ignore_errors=True)
