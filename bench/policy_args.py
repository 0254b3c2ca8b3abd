"""The arguments and the loading the policy diagnostics share (``noise_gap.py``, ``clock_gait.py``): a run folder,
its robot and reference, a checkpoint, the evaluation's robots and seconds, and a JSON output; the command-box
scripts' ``--commands`` (``bench_box.py``, ``box_falls.py``); the held-command scripts' list of commands and
run folder (``box_turn.py``, ``box_envelope.py``); and the checkpoint a ``--select schedule`` run exported
(``box_envelope.py``, ``box_fall_rate.py``)."""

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


def add_box_option(ap: argparse.ArgumentParser) -> None:
    """``--commands BOX``: evaluate a command-box run on this box instead of the one it trained on
    (``bench_box.py``, ``box_falls.py``)."""
    ap.add_argument("--commands", default=None, metavar="BOX",
                    help="evaluate on this box (gaitref train's --commands syntax, e.g. "
                    "vx=-0.3:0.5,vy=-0.15:0.15,wz=-0.8:0.8) instead of the run's own: a run trained on a wider box, "
                    "judged on the issue's")


def box_option(ap: argparse.ArgumentParser, text: str | None, lib: Any) -> Any:
    """The box ``--commands`` gave (:func:`rl.env.commands.parse_box`), checked to lie inside ``lib``'s grid as
    ``gaitref train`` checks it (beyond its reachable box the nearest reference is used), or None; a bad one is
    ``ap``'s one-line error."""
    from gaitref.errors import GaitrefError
    from rl.env.commands import check_box, parse_box

    if text is None:
        return None
    try:
        box = parse_box(text)
        check_box(box, lib)
    except GaitrefError as e:
        ap.error(str(e))
    return box


def held_commands(text: str) -> Any:
    """``(P, 3)`` commands [m/s, m/s, rad/s] from ``"vx,vy,wz;vx,vy,wz;..."`` (``box_turn.py``,
    ``box_envelope.py``); a bad one exits with a one-line message."""
    import numpy as np

    try:
        c = np.array([[float(x) for x in part.split(",")] for part in text.split(";") if part.strip()])
    except ValueError:
        raise SystemExit(f"--commands: expected 'vx,vy,wz;vx,vy,wz;...' (got {text!r})") from None
    if c.ndim != 2 or c.shape[1] != 3:
        raise SystemExit(f"--commands: expected three numbers per command (got {text!r})")
    return c


def box_run_library(run: Path) -> tuple[Any, Any]:
    """``(library, robot)`` of a command-box run folder (its ``library.npz``); another folder exits with a
    one-line message."""
    if not (run / "library.npz").is_file():
        raise SystemExit(f"{run}: no library.npz: not a command-box run folder (gaitref train LIB --commands ...)")
    from gaitref.authoring.library import load_with_robot

    return load_with_robot(run / "library.npz")


def add_checkpoint_options(ap: argparse.ArgumentParser) -> None:
    """``--exported`` (the checkpoint the run's selection exported) or ``--checkpoint FILE`` (default: the newest)
    (``box_fall_rate.py``, ``mirror_gap.py``); :func:`checkpoint_option` reads them."""
    ap.add_argument("--exported", action="store_true",
                    help="the checkpoint gaitref train --select schedule, box or gains exported (the run's "
                    "selection.json)")
    ap.add_argument("--checkpoint", type=Path, default=None, help="a model_*.pt of the run (default: the newest)")


def checkpoint_option(ap: argparse.ArgumentParser, args: argparse.Namespace) -> Path | None:
    """The checkpoint :func:`add_checkpoint_options`' arguments name (``None``: the newest); both given is ``ap``'s
    one-line error."""
    if args.exported and args.checkpoint is not None:
        ap.error("give --exported or --checkpoint, not both")
    return exported_checkpoint(args.run) if args.exported else args.checkpoint


def exported_checkpoint(run: Path) -> Path:
    """The checkpoint a ``--select`` run exported (its ``selection.json``: a ``model_<N>.pt`` or, with
    ``--select-average``, an ``average_<A>-<B>.pt``); exits with a line otherwise."""
    return exported_selection(run)[1]


def exported_selection(run: Path) -> tuple[int, Path]:
    """The iteration and the checkpoint file a ``--select`` run exported (:func:`exported_checkpoint`; an
    average's iteration is its newest checkpoint's)."""
    import json
    import re

    try:
        sel = json.loads((run / "selection.json").read_text())
        iteration = int(sel["iteration"])
        name = str(sel.get("checkpoint", f"model_{iteration}.pt"))
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as e:
        raise SystemExit(f"{run}: no readable selection.json ({e.__class__.__name__}): not a --select schedule, box "
                         "or gains run") from None
    if not re.fullmatch(r"(model_\d+|average_\d+-\d+)\.pt", name):
        raise SystemExit(f"{run}: selection.json names {name!r}, not a checkpoint file of the run")
    path = run / "checkpoints" / name
    if not path.is_file():
        raise SystemExit(f"{run}: selection.json names {name}, which is not in checkpoints/")
    return iteration, path
