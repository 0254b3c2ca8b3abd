"""Shared fixtures: robots load once per session."""

from __future__ import annotations

import pytest

from gaitref.gait import GaitParams
from gaitref.robot import Robot, load_robot


@pytest.fixture(scope="session")
def mos() -> Robot:
    return load_robot("mos")


@pytest.fixture(scope="session")
def g1() -> Robot:
    return load_robot("g1")


@pytest.fixture(scope="session")
def mos_ref_04(mos):
    """The paper's vx = 0.4 m/s reference on MOS (4 cycles)."""
    from gaitref.reference import make_reference

    return make_reference(mos, GaitParams.for_robot(mos.spec.gait_defaults, vx=0.4, cycles=4))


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
