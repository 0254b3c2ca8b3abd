"""The run folder: what a training run leaves on disk, and the one place that reads and writes it.

::

    RUN/config.json         the resolved TrainConfig (``train``), the physics, the reference's hash and path,
                            the robot, the observation layout and the software it ran on (``versions``)
    RUN/progress.csv        one row per completed iteration (:func:`progress_columns`)
    RUN/tb/                 TensorBoard event files
    RUN/checkpoints/model_N.pt  the state after iteration N completed (tensors only: read without unpickling)
    RUN/walking.json        the first confirmed walk, the first stable walk and the last evaluation
    RUN/policy.pt, policy.onnx, policy.json   the export (:mod:`rl.runs.export`)
    RUN/library.npz         a command-box run's gait library (the player needs it beside policy.json)
"""

from __future__ import annotations

import csv
import io
import json
import os
import re
from pathlib import Path
from typing import Any

from gaitref.atomic import atomic_output, write_text_atomic
from gaitref.errors import GaitrefError, TrainingError
from gaitref.simulation.scene import PhysicsConfig
from gaitref.simulation.timing import CLOCK_RATE_RANGE
from rl.config import TrainConfig

COLUMNS = (
    "iteration", "samples", "wall_s", "samples_per_s", "performance", "imitation", "omega_mean",
    "performance_step", "imitation_step", "episode_length_s", "fall_fraction", "vx", "vy", "wz", "episodes",
    "value_loss", "surrogate_loss", "entropy", "learning_rate", "action_std", "collect_s", "learn_s",
)


def software_versions() -> dict[str, str]:
    """The versions of the software a run's numbers depend on (physics and learning), for its config.json:
    gaitref, MuJoCo, torch, rsl-rl-lib, numpy and Python (a package not installed reads "not installed")."""
    import platform
    from importlib.metadata import PackageNotFoundError, version

    out = {"python": platform.python_version()}
    for name in ("gaitref", "mujoco", "torch", "rsl-rl-lib", "numpy"):
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            out[name] = "not installed"
    return out


#: Columns of the periodic deterministic evaluation (empty on rows without one); ``walks`` is 1 or 0;
#: ``eval_failed`` the criterion's first failed check, in words (empty when it walks).
EVAL_COLUMNS = (
    "eval_vx", "eval_vy", "eval_wz", "eval_falls", "eval_step_hz", "eval_clearance_m", "eval_double_support",
    "eval_imitation_rms", "walks", "eval_failed",
)

#: The columns of ``progress.csv`` that hold words, not numbers.
TEXT_COLUMNS = ("eval_failed",)


#: Columns of the target curriculum (``EnvConfig.target_curriculum``): its progress in [0, 1] and the command
#: the training environments had in the iteration.
CURRICULUM_COLUMNS = ("curriculum_progress", "command_vx", "command_vy", "command_wz")


#: Columns of the adaptive anchor (``EnvConfig.action_offset = "adaptive"``, :mod:`rl.env.anchor`): the shares of
#: the iteration's steps with w^P < 1 and w^P > 1, and the anchor's reference share for the next iteration.
ANCHOR_COLUMNS = ("imitation_encouraged", "imitation_discouraged", "anchor_share")


#: Column of the learned and steered clocks (``EnvConfig.clock``): the mean phase rate over the iteration's
#: steps, as a multiple of the reference's.
CLOCK_COLUMNS = ("clock_rate",)
#: Column of the steered clock: where the evaluation (and the exported policy) started it, the critic's choice
#: (:func:`rl.env.clock_start.critic_start_rate`), in the rows of evaluated iterations.
STEERED_COLUMNS = ("clock_start_rate",)
#: Under command_sampling "focus": the mean over the box's cells of their running share of tracked commands
#: (rl.env.command_focus; it restarts from 0 when a run is resumed).
FOCUS_COLUMNS = ("command_mastery",)
#: With --symmetry or --mirror-loss: the actor's mirror MSE over the update (rsl-rl's symmetry loss: its mean action
#: on mirrored observations against the mirror of its mean action).
MIRROR_COLUMNS = ("mirror_loss",)


def ramp_column(key: str) -> str:
    """The column of the ramped term ``key`` ("group.term"): ``scale_<group>_<term>``, its scale during the
    iteration's steps."""
    return "scale_" + key.replace(".", "_")


def ramp_columns(cfg: TrainConfig) -> tuple[str, ...]:
    """Under a reward ramp (``RewardConfig.ramp``): :func:`ramp_column` of each ramped term."""
    return tuple(ramp_column(key) for key in cfg.env.rewards.ramp)


def progress_columns(cfg: TrainConfig) -> tuple[str, ...]:
    """The columns of ``progress.csv`` for a config: fixed ones, evaluation, those of the options in force (the
    ramped scales among them, :func:`ramp_columns`), then each reward term's mean episode sum
    (``term_<group>_<term>``)."""
    from rl.rewards.terms import GROUPS

    terms = tuple(f"term_{g}_{t}" for g in GROUPS for t in getattr(cfg.env.rewards, g))
    curriculum = CURRICULUM_COLUMNS if cfg.env.target_curriculum else ()
    anchor = ANCHOR_COLUMNS if cfg.env.action_offset == "adaptive" else ()
    clock = CLOCK_COLUMNS if cfg.env.clock in ("learned", "steered") else ()
    clock += STEERED_COLUMNS if cfg.env.clock == "steered" else ()
    focus = FOCUS_COLUMNS if cfg.env.commands is not None and cfg.env.command_sampling == "focus" else ()
    mirror = MIRROR_COLUMNS if cfg.ppo.symmetry or cfg.ppo.mirror_loss > 0 else ()
    return COLUMNS + EVAL_COLUMNS + curriculum + anchor + clock + focus + mirror + ramp_columns(cfg) + terms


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
    import torch

    path = Path(run) / "checkpoints" / f"model_{iteration}.pt"
    with atomic_output(path) as tmp, tmp.open("wb") as f:
        torch.save({**state, "iter": int(iteration)}, f)
        f.flush()
        os.fsync(f.fileno())
    return path


def read_checkpoint(path: Path) -> dict[str, Any]:
    """Load a checkpoint safely (``weights_only=True``) and check its layout; raises TrainingError."""
    import torch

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
    env = d["train"].get("env")
    if isinstance(env, dict) and env.get("action_offset") == "adaptive":
        # the adaptive anchor moved in training (rl.env.anchor): a trained policy's anchor is its newest share
        env["anchor_share"] = trained_anchor_share(run / "progress.csv", float(env.get("anchor_share", 1.0)))
    if isinstance(env, dict) and env.get("clock") == "steered":
        # the steered clock's start moved in training (rl.env.clock_start): evaluations start at its newest choice
        lo, hi = env.get("clock_rate_range") or CLOCK_RATE_RANGE
        env["clock_start_rate"] = trained_value(run / "progress.csv", "clock_start_rate",
                                                float(env.get("clock_start_rate", 1.0)), float(lo), float(hi))
    return d


def run_command_box(run: Path) -> tuple[tuple[float, float], ...] | None:
    """The command box ``run`` trained on (per axis (lo, hi), vx [m/s], vy [m/s], wz [rad/s]), or None for a run
    on one reference (:func:`load_run_config`'s checks apply)."""
    return TrainConfig.from_dict(load_run_config(Path(run))["train"]).env.commands


def trained_anchor_share(progress_csv: Path, default: float) -> float:
    """The adaptive anchor's reference share after the newest iteration in ``progress_csv`` (``default`` when it
    has none)."""
    return trained_value(progress_csv, "anchor_share", default, 0.0, 1.0)


def trained_value(progress_csv: Path, column: str, default: float, lo: float, hi: float) -> float:
    """The newest value in [lo, hi] of ``column`` in ``progress_csv`` (``default`` when it has none)."""
    value = default
    try:
        with progress_csv.open(newline="") as f:
            for row in csv.DictReader(f):
                try:
                    number = float(row.get(column) or "")
                except ValueError:
                    continue
                if lo <= number <= hi:
                    value = number
    except (OSError, UnicodeDecodeError, csv.Error):
        return default
    return value


def truncate_progress(path: Path, last_iteration: int, fieldnames: tuple[str, ...]) -> dict[str, str] | None:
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


def run_physics(saved: dict[str, Any]) -> PhysicsConfig:
    """The physics settings a run was trained with (from its config.json; older runs: the defaults)."""
    physics = saved.get("physics", {})
    try:
        return PhysicsConfig(**physics) if isinstance(physics, dict) else PhysicsConfig()
    except (TypeError, ValueError) as e:
        raise GaitrefError(f"invalid physics settings in config.json: {e}") from e
