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
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import logging
import math
import os
import shutil
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import torch

from gaitref.errors import GaitrefError
from gaitref.reference import Reference
from gaitref.robot import Robot
from rl.config import TrainConfig
from rl.env import MimicEnv

COLUMNS = (
    "iteration", "samples", "wall_s", "samples_per_s", "performance", "imitation", "omega_mean",
    "performance_step", "imitation_step", "episode_length_s", "fall_fraction", "vx", "vy", "wz", "episodes",
    "value_loss", "surrogate_loss", "entropy", "learning_rate", "action_std", "collect_s", "learn_s",
)


class TrainingError(GaitrefError):
    """Training cannot go on (NaN, bad run folder, ...)."""


class Interrupted(GaitrefError):
    """Training stopped by Ctrl-C after writing a checkpoint (``.checkpoint``)."""

    def __init__(self, message: str, checkpoint: Path) -> None:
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


def latest_checkpoint(run: Path) -> Path:
    cks = sorted((run / "checkpoints").glob("model_*.pt"), key=lambda p: int(p.stem.split("_")[1]))
    if not cks:
        raise TrainingError(f"{run}: no checkpoints in {run / 'checkpoints'}")
    return cks[-1]


def load_run_config(run: Path) -> dict[str, Any]:
    path = run / "config.json"
    try:
        return json.loads(path.read_text())
    except FileNotFoundError as e:
        raise TrainingError(f"{run} is not a training run (no config.json)") from e
    except (OSError, json.JSONDecodeError) as e:
        raise TrainingError(f"cannot read {path}: {e}") from e


def make_runner(env: MimicEnv, cfg: TrainConfig):
    from rsl_rl.runners import OnPolicyRunner

    with contextlib.redirect_stdout(io.StringIO()):  # the runner prints its networks
        return OnPolicyRunner(env, cfg.rsl_rl_dict(), log_dir=None, device="cpu")


def policy_metadata(robot: Robot, ref: Reference, env: MimicEnv, cfg: TrainConfig) -> dict[str, Any]:
    return {
        "robot": robot.name, "model_hash": robot.model_hash, "reference_hash": ref.meta["content_hash"],
        "joint_names": list(robot.joint_names), "q_nominal": robot.q_nominal.tolist(),
        "action_scale": cfg.env.action_scale, "action": "joint target = q_nominal + action_scale * action [rad]",
        "control_rate_hz": 1.0 / env.dt, "pd_rate_hz": 1.0 / env.physics.timestep,
        "observation": {"actor": [list(b) for b in env.layout.actor], "critic": [list(b) for b in env.layout.critic]},
        "target": list(cfg.env.target), "weighting": cfg.env.weighting,
        "reference_cycle_frames": env.fpc,
    }


def train(robot: Robot, ref: Reference, cfg: TrainConfig, run: Path, *, resume: bool = False,
          reference_path: Path | None = None,
          on_iteration: Callable[[dict[str, float], int, int], bool | None] | None = None) -> Path:
    """Train for ``cfg.iterations`` iterations into ``run``; with ``resume``, continue the run there.

    ``on_iteration(row, done, total)`` is called after every iteration (progress bars); if it
    returns True, training stops early (and still saves and exports).
    Returns the run folder. Raises :class:`Interrupted` after Ctrl-C (a checkpoint is written).
    """
    run = Path(run)
    if resume:
        start_ckpt = latest_checkpoint(run)
    else:
        if run.exists() and any(run.iterdir()):
            raise TrainingError(f"run folder {run} exists and is not empty: choose another --out or --resume it")
        (run / "checkpoints").mkdir(parents=True, exist_ok=True)
    torch.manual_seed(cfg.seed)
    torch.set_num_threads(max(1, os.cpu_count() or 1))
    env = MimicEnv(robot, ref, cfg.env, seed=cfg.seed)
    runner = make_runner(env, cfg)
    alg = runner.alg
    start_it = 0
    if resume:
        runner.load(str(start_ckpt))
        start_it = runner.current_learning_iteration + 1
    meta = policy_metadata(robot, ref, env, cfg)
    if not resume:
        ref_file = str(Path(reference_path).resolve()) if reference_path is not None else None
        (run / "config.json").write_text(json.dumps({"train": cfg.to_dict(), "reference_path": ref_file, **meta},
                                                    indent=2))

    from torch.utils.tensorboard import SummaryWriter

    writer = SummaryWriter(str(run / "tb"), purge_step=start_it if resume else None)
    csv_path = run / "progress.csv"
    new_csv = not csv_path.exists()
    fcsv = csv_path.open("a", newline="")
    w = csv.DictWriter(fcsv, fieldnames=COLUMNS)
    if new_csv:
        w.writeheader()
    samples_per_it = cfg.env.num_envs * cfg.ppo.num_steps_per_env
    total = start_it + cfg.iterations
    prior_samples = start_it * samples_per_it
    t_start = time.perf_counter()
    last = {"performance": 0.0, "imitation": 0.0, "episode_length_s": 0.0, "fall_fraction": 0.0,
            "vx": 0.0, "vy": 0.0, "wz": 0.0}
    it = start_it - 1
    obs = env.get_observations()
    alg.train_mode()
    try:
        for it in range(start_it, total):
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
            }
            w.writerow(row)
            fcsv.flush()
            for k in ("performance", "imitation", "omega_mean", "performance_step", "imitation_step",
                      "episode_length_s", "fall_fraction", "vx", "vy", "wz", "samples_per_s", "value_loss",
                      "surrogate_loss", "entropy", "learning_rate", "action_std"):
                writer.add_scalar(f"gaitref/{k}", row[k], it)
            if it % cfg.save_interval == 0:
                runner.save(str(run / "checkpoints" / f"model_{it}.pt"))
            if on_iteration is not None and on_iteration(row, it - start_it + 1, cfg.iterations):
                break
    except KeyboardInterrupt:
        ck = run / "checkpoints" / f"model_{max(it, 0)}.pt"
        runner.current_learning_iteration = max(it, 0)
        runner.save(str(ck))
        fcsv.close()
        writer.close()
        raise Interrupted(f"interrupted at iteration {it}: checkpoint {ck}; continue with --resume {run}", ck) from None
    runner.current_learning_iteration = max(it, 0)
    runner.save(str(run / "checkpoints" / f"model_{max(it, 0)}.pt"))
    fcsv.close()
    writer.close()
    export_policy(runner, run, meta)
    return run


def export_policy(runner: Any, run: Path, meta: dict[str, Any]) -> None:
    """TorchScript ``policy.pt``, ONNX ``policy.onnx`` (input ``obs``, output ``actions``) and ``policy.json``."""
    tmp = run / ".export"
    shutil.rmtree(tmp, ignore_errors=True)
    runner.export_policy_to_jit(str(tmp), "policy.pt")
    onnx_log = logging.getLogger("torch.onnx")
    level = onnx_log.level
    onnx_log.setLevel(logging.ERROR)  # the exporter warns about torchvision ops this policy does not use
    try:
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            runner.export_policy_to_onnx(str(tmp), "policy.onnx")
    finally:
        onnx_log.setLevel(level)
    import onnx

    model = onnx.load(str(tmp / "policy.onnx"))  # the exporter may split weights into policy.onnx.data
    onnx.save_model(model, str(tmp / "policy_single.onnx"), save_as_external_data=False)
    os.replace(tmp / "policy_single.onnx", tmp / "policy.onnx")
    (tmp / "policy.json").write_text(json.dumps(meta, indent=2))
    for name in ("policy.pt", "policy.onnx", "policy.json"):
        os.replace(tmp / name, run / name)
    shutil.rmtree(tmp, ignore_errors=True)
