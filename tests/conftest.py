"""Shared fixtures: robots, the vx = 0.4 m/s reference file and a tiny finished run are made once per session.

Tests that change a run copy it first (:func:`copy_run`)."""

from __future__ import annotations

import shutil
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import pytest

from gaitref.authoring.gait import GaitParams
from gaitref.robot import Robot, load_robot


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on now (for the studio's servers)."""
    import socket

    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def mos_gait(**values) -> GaitParams:
    """MOS's gait (its spec's [gait], the one home of those numbers) with ``values`` changed."""
    from gaitref.robot import load_robot_spec

    return GaitParams.for_robot(load_robot_spec("mos").gait_defaults, **values)


@pytest.fixture(scope="session")
def mos() -> Robot:
    return load_robot("mos")


@pytest.fixture(scope="session")
def g1() -> Robot:
    return load_robot("g1")


@pytest.fixture(scope="session")
def mos_ref_04(mos):
    """The paper's vx = 0.4 m/s reference on MOS (4 cycles)."""
    from gaitref.authoring.reference import make_reference

    return make_reference(mos, GaitParams.for_robot(mos.spec.gait_defaults, vx=0.4, cycles=4))


@pytest.fixture(scope="session")
def ref_file(tmp_path_factory, mos) -> Path:
    """The vx = 0.4 m/s reference on MOS (3 cycles), saved once; tests only read it."""
    from gaitref.authoring import reference

    ref = reference.make_reference(mos, GaitParams.for_robot(mos.spec.gait_defaults, vx=0.4, cycles=3))
    return reference.save(ref, tmp_path_factory.mktemp("ref") / "ref.npz")


@dataclass(frozen=True)
class TinyRun:
    """A finished default-preset run of 3 iterations (checkpoints 0, 1, 2) on :func:`ref_file`."""

    path: Path
    ref: Any  # the gaitref.authoring.reference.Reference it was trained on
    cfg: Any  # its rl.config.TrainConfig


@pytest.fixture(scope="session")
def tiny_run(tmp_path_factory, mos, ref_file) -> TinyRun:
    """8 robots x 4 steps, 8-8 networks, a 0.2 s evaluation of 2 robots; made once, read by many tests."""
    from gaitref.authoring import reference
    from rl.presets import default_config
    from rl.training.loop import train

    cfg = default_config()
    cfg = replace(cfg, env=replace(cfg.env, num_envs=8, threads=1),
                  ppo=replace(cfg.ppo, num_steps_per_env=4, actor_hidden=(8, 8), critic_hidden=(8, 8)),
                  iterations=3, save_interval=1, eval_envs=2, eval_seconds=0.2)
    ref = reference.load(ref_file, mos)
    run = train(mos, ref, cfg, tmp_path_factory.mktemp("runs") / "run", reference_path=ref_file)
    return TinyRun(run, ref, cfg)


def copy_run(run: Path, dest: Path) -> Path:
    """A copy of run folder ``run`` in ``dest`` (for tests that change it)."""
    return Path(shutil.copytree(run, dest / "run"))


@pytest.fixture
def cli(capsys):
    """Run ``gaitref`` in process: returns (exit code, stdout, stderr)."""
    from gaitref_cli.main import main

    def run(argv) -> tuple[int, str, str]:
        try:
            main([str(a) for a in argv])
            code = 0
        except SystemExit as e:
            code = int(e.code or 0)
        out, err = capsys.readouterr()
        return code, out, err

    return run
