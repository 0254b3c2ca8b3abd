"""The gaitref command line: outputs, one-line errors with exit code 2, no stray files, fast start."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from gaitref.authoring import reference


def test_make_writes_a_valid_reference_and_prints_a_summary(tmp_path, cli, mos):
    """make prints robot, command, duration, frames, IK residual and joint-limit margin."""
    out = tmp_path / "ref.npz"
    code, stdout, _ = cli(["make", "--vx", "0.15", "--cycles", "2", "--out", str(out)])
    assert code == 0
    for word in ("robot", "command", "duration", "frames", "ik residual max", "joint-limit margin"):
        assert word in stdout
    ref = reference.load(out, mos)
    assert ref.meta["gait"]["vx"] == 0.15


def test_info_and_plot(tmp_path, cli):
    """info summarises an existing file; plot writes a non-empty PNG."""
    ref = tmp_path / "ref.npz"
    assert cli(["make", "--vx", "-0.4", "--cycles", "2", "--out", str(ref)])[0] == 0
    code, stdout, _ = cli(["info", str(ref)])
    assert code == 0 and "-0.40 m/s" in stdout
    png = tmp_path / "ref.png"
    assert cli(["plot", str(ref), "--out", str(png)])[0] == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000


def test_g1_reference_in_one_command(tmp_path, cli, g1):
    """--robot g1 works with the G1 spec's defaults."""
    out = tmp_path / "g1.npz"
    assert cli(["make", "--robot", "g1", "--vx", "0.3", "--cycles", "2", "--out", str(out)])[0] == 0
    assert reference.load(out, g1).meta["robot"]["name"] == "g1"


@pytest.mark.parametrize(
    "argv, match",
    [
        (["make", "--period", "-1", "--out", "{tmp}/x.npz"], "step_period must be > 0"),
        (["make", "--robot", "atlas", "--out", "{tmp}/x.npz"], "unknown robot 'atlas'"),
        (["make", "--out", "/nonexistent-dir/x.npz"], "does not exist"),
        (["make", "--vx", "3", "--cycles", "2", "--out", "{tmp}/x.npz"], "reachable vx in"),
        (["make", "--vx", "abc", "--out", "{tmp}/x.npz"], "--vx"),
        (["make", "--double-support", "0.95", "--out", "{tmp}/x.npz"], "double_support"),
        (["info", "{tmp}/missing.npz"], "no such file"),
        (["info", "{tmp}/garbage.npz"], "not an .npz"),
        (["plot", "{tmp}/garbage.npz", "--out", "{tmp}/x.png"], "not an .npz"),
        (["frobnicate"], "No such command"),
    ],
)
def test_bad_input_gives_one_line_error_exit_2_and_no_file(tmp_path, cli, argv, match):
    """Every bad input: exit code 2, a single stderr line naming the problem, no traceback, no output file."""
    (tmp_path / "garbage.npz").write_text("not a zip")
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    code, _, err = cli(argv)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert match in lines[0]
    assert "Traceback" not in err
    assert not (tmp_path / "x.npz").exists() and not (tmp_path / "x.png").exists()
    assert [p.name for p in tmp_path.iterdir()] == ["garbage.npz"]


def test_every_option_has_help():
    """--help of each command documents each of its options."""
    import click
    import typer.main

    from gaitref_cli.app import app

    group = typer.main.get_command(app)
    for name, cmd in group.commands.items():
        for param in cmd.params:
            if isinstance(param, click.Option) and param.name != "help":
                assert param.help, f"{name} --{param.name} has no help"


def _imports_after(code: str) -> set[str]:
    script = f"import sys\n{code}\nprint(' '.join(sorted(sys.modules)))"
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    res = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env, check=True)
    return set(res.stdout.split())


def test_help_and_make_never_import_torch(tmp_path):
    """The CLI module, --help and make leave torch (and mujoco, matplotlib) unimported."""
    mods = _imports_after(
        "from gaitref_cli.main import main\n"
        "try:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
        f"main(['make', '--vx', '0.4', '--cycles', '2', '--out', r'{tmp_path / 'r.npz'}'])"
    )
    assert "torch" not in mods
    assert "mujoco" not in mods and "matplotlib" not in mods
    assert (tmp_path / "r.npz").exists()


def test_version_names_the_release(cli):
    """``gaitref --version`` prints the package's version (the one the CHANGELOG's release names) and exits 0."""
    from gaitref import __version__

    code, out, err = cli(["--version"])
    assert (code, out.strip(), err) == (0, f"gaitref {__version__}", "")
