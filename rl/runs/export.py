"""The exported policy of a run: TorchScript ``policy.pt``, ONNX ``policy.onnx`` and its contract
``policy.json`` (:func:`policy_metadata`; read by :mod:`gaitref.deploy.player` and a robot's own loop)."""

from __future__ import annotations

import contextlib
import io
import json
import logging
import os
import shutil
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

import torch

from gaitref.authoring.library import GaitLibrary
from gaitref.authoring.reference import Reference
from gaitref.robot import Robot
from rl.config import TrainConfig
from rl.env.mimic import MimicEnv
from rl.runs.folder import load_run_config, restore_latest, run_physics
from rl.training.runner import make_runner


def policy_metadata(robot: Robot, ref: Reference | GaitLibrary, env: MimicEnv, cfg: TrainConfig) -> dict[str, Any]:
    """``policy.json``: what a controller needs to run the policy without gaitref's training code."""
    meta = {
        "robot": robot.name, "model_hash": robot.model_hash, "reference_hash": ref.meta.get("content_hash"),
        "joint_names": list(robot.joint_names), "q_nominal": robot.q_nominal.tolist(),
        "action_scale": cfg.env.action_scale, "action_offset": cfg.env.action_offset,
        "action": {"nominal": "joint target = q_nominal + action_scale * action [rad]",
                   "reference": "joint target = reference_cycle_joint_pos[i] + action_scale * action [rad], i = the "
                                "frame of the current phase",
                   "adaptive": "joint target = q_nominal + anchor_share * (reference_cycle_joint_pos[i] - q_nominal) "
                               "+ action_scale * action [rad], i = the frame of the current phase"
                   }[cfg.env.action_offset],
        "phase": ("observation phase = (sin, cos)(2 pi i / reference_cycle_frames), i advancing one frame per step"
                  if cfg.env.clock == "reference" else
                  "observation phase = (sin, cos)(2 pi i / reference_cycle_frames), i advancing by clock's rate per "
                  "step (fractional; the cycle's values at i interpolated linearly between its two frames)"),
        "control_rate_hz": 1.0 / env.dt, "pd_rate_hz": 1.0 / env.physics.timestep,
        "training_physics": asdict(env.physics),
        "observation": {"actor": [list(b) for b in env.layout.actor], "critic": [list(b) for b in env.layout.critic]},
        "target": list(cfg.env.target), "weighting": cfg.env.weighting,
        "reference_cycle_frames": env.fpc,
        "gait": {"step_period_s": env.step_period_s, "swing_height_m": env.swing_height_m,
                 "double_support": env.double_support, "imitated_step_period_s": env.imitated_step_period_s},
        "imitated_joints": [int(i) for i in env.imitated],
    }
    if cfg.env.clock == "learned":  # the network's last output sets the phase rate
        meta["clock"] = {"kind": "learned", "rate_range": list(cfg.env.clock_rate_range),
                         "gain": cfg.env.clock_gain_value,
                         "rule": "i += clip(1 + gain * actions[nj], rate_range) frames per control step, "
                                 "modulo reference_cycle_frames"}
    elif cfg.env.clock == "steered":  # the network's last output moves the phase rate, a state it observes
        meta["clock"] = {"kind": "steered", "rate_range": list(cfg.env.clock_rate_range),
                         "gain": cfg.env.clock_gain_value, "start_rate": float(env.clock_start_rate),
                         "rule": "rate = clip(rate + gain * control_dt * actions[nj], rate_range), starting at "
                                 "start_rate (the rate training's critic valued most) and observed as the term "
                                 "clock_rate; i += rate frames per control step, modulo reference_cycle_frames"}
    if cfg.env.action_offset == "adaptive":  # where Eq. 6 has moved the anchor (rl.env.anchor)
        meta["anchor_share"] = float(env.anchor_share)
    if env.library is not None:  # the offsets depend on the command: the controller needs the library
        meta["library"] = {"content_hash": ref.meta.get("content_hash"),
                           "commands": [list(b) for b in cfg.env.commands],
                           # how a command beyond the reachable box finds its reference (GaitLibrary.reference_commands)
                           "reach": cfg.env.library_reach}
        if cfg.env.action_offset == "reference":
            meta["action"] = ("joint target = the gait library's joint_pos blended at the command "
                              "(gaitref.authoring.library.GaitLibrary.at), frame i + action_scale * action [rad]")
        return meta
    return {
        **meta,
        # the reference imitated: the one given, or (--retime) the one gaitref re-made from it
        "imitated_reference_hash": env.ref.meta.get("content_hash"),
        "reference_cycle_joint_pos": env.cycle_q.tolist(),
        # training's reference state initialisation, per cycle frame (base-heading frame velocities)
        "reference_cycle_state": {
            "base_height_m": env._init_qpos[:, 2].tolist(),
            "base_lin_vel": env._init_qvel[:, 0:3].tolist(),
            "base_ang_vel": env._init_qvel[:, 3:6].tolist(),
            "joint_vel": env._init_qvel[:, env.index.dof].tolist(),
        },
    }


def export_checkpoint(robot: Robot, ref: Reference, run: Path, *, threads: int = 0) -> Path:
    """Export the newest checkpoint of ``run`` as its policy (for a run stopped between its last
    checkpoint and its export); returns the checkpoint exported."""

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
