"""The arguments and the loading the policy diagnostics share (``noise_gap.py``, ``clock_gait.py``): a run folder,
its robot and reference, a checkpoint, the evaluation's robots and seconds, and a JSON output."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any


def policy_parser(doc: str | None, *, seconds: float = 20.0) -> argparse.ArgumentParser:
    """An argument parser with the shared arguments (``run``, ``--robot``, ``--ref``, ``--checkpoint``,
    ``--seconds``, ``--robots``, ``--json``); a script adds its own."""
    ap = argparse.ArgumentParser(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run", type=Path, help="a training run folder")
    ap.add_argument("--robot", default="mos", help="built-in robot or a robot spec .toml")
    ap.add_argument("--ref", type=Path, required=True, help="the run's reference .npz")
    ap.add_argument("--checkpoint", type=Path, default=None, help="a checkpoint of the run (default: the newest)")
    ap.add_argument("--seconds", type=float, default=seconds)
    ap.add_argument("--robots", type=int, default=16)
    ap.add_argument("--json", type=Path, default=None)
    return ap


def load_policy_env(args: argparse.Namespace) -> tuple[Any, Any, Any, Any]:
    """``(reference, evaluation environment, actor, TrainConfig)`` of the run ``args`` name
    (:func:`rl.evaluation.policy.evaluation_env`: nominal physics, episodes longer than ``args.seconds``)."""
    from gaitref.authoring import reference
    from gaitref.robot import load_robot
    from rl.evaluation.policy import evaluation_env

    robot = load_robot(args.robot)
    ref = reference.load(args.ref, robot)
    env, actor, cfg = evaluation_env(robot, ref, args.run, args.robots, args.seconds, args.checkpoint)
    return ref, env, actor, cfg
