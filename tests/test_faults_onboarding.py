"""Hostile inputs on the newer surfaces: robot init/check, randomisation files, sweeps, play.

The promise of docs/reliability.md, in process through the CLI's entry point: bad input is exit 2
with one line on stderr and nothing left behind; a check that runs and fails is exit 3 with its
verdict and problems on stderr.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from synthetic_biped import write_biped, write_quadruped

from gaitref.errors import EXIT_CHECK_FAILED

ROOT = Path(__file__).parents[1]
SHIPPED_POLICY = ROOT / "examples" / "policies" / "mos_vx0.4" / "policy.onnx"


def assert_one_line_error(code: int, err: str, match: str | None = None) -> str:
    """Exit 2, one stderr line, no traceback; returns the line."""
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    assert lines[0].startswith("gaitref: error: "), lines[0]
    if match is not None:
        assert match in lines[0], lines[0]
    return lines[0]


def binary_file(path: Path) -> Path:
    path.write_bytes(bytes(range(256)) * 8)
    return path


# -- robot check -------------------------------------------------------------------------------------

def test_robot_check_of_a_robot_that_is_not_ready_exits_3_with_its_problems_on_stderr(cli, tmp_path):
    """A robot too soft to stand is NOT READY: exit 3, the verdict and problems on stderr, the report on stdout."""
    spec = write_biped(tmp_path)
    spec.write_text(spec.read_text().replace("kp = 50.0", "kp = 0.3"))
    code, out, err = cli(["robot", "check", spec, "--no-reach", "--json", tmp_path / "r.json"])
    assert code == EXIT_CHECK_FAILED == 3, err
    assert err.splitlines()[0].startswith("gaitref: NOT READY: holding the nominal posture"), err
    assert "READY" not in out  # the verdict is not on stdout, where a pipe would take it for output
    assert "standing test" in out and "FAILS" in out
    assert json.loads((tmp_path / "r.json").read_text())["ready"] is False  # the report is still written


def test_robot_check_lists_each_problem_on_stderr(cli, tmp_path):
    spec = write_biped(tmp_path)
    spec.write_text(spec.read_text().replace("'left_knee'", "'left_kne'"))
    code, out, err = cli(["robot", "check", spec, "--no-reach"])
    assert code == 3
    lines = err.strip().splitlines()
    assert lines[0].startswith("gaitref: NOT READY") and len(lines) == 2
    assert lines[1].startswith("gaitref: problem: ") and "left_kne" in lines[1]


@pytest.mark.parametrize("case", ["missing", "invalid toml", "binary", "folder without a spec", "unknown name"])
def test_robot_check_of_an_unreadable_spec_is_bad_input(cli, tmp_path, case):
    """A spec that cannot be read at all is exit 2 (bad input), not a NOT READY report and not exit 0."""
    arg = {"missing": lambda: tmp_path / "nope.toml",
           "invalid toml": lambda: (tmp_path / "bad.toml").write_text("name = [") and tmp_path / "bad.toml",
           "binary": lambda: binary_file(tmp_path / "bin.toml"),
           "folder without a spec": lambda: tmp_path,
           "unknown name": lambda: "atlas"}[case]()
    code, out, err = cli(["robot", "check", arg, "--no-reach", "--json", tmp_path / "r.json"])
    assert_one_line_error(code, err)
    assert out == "" and not (tmp_path / "r.json").exists()


# -- robot init --------------------------------------------------------------------------------------

def test_robot_init_refuses_a_quadruped_and_says_what_it_found(cli, tmp_path):
    urdf = write_quadruped(tmp_path)
    out = tmp_path / "quad.toml"
    code, _, err = cli(["robot", "init", urdf, "--out", out])
    line = assert_one_line_error(code, err, "not a biped: 4 limbs reach the ground")
    for leg in ("FL", "FR", "RL", "RR"):
        assert f"{leg}_calf_link (3 joints: {leg}_hip, {leg}_thigh, {leg}_calf)" in line
    assert not out.exists()


def test_robot_init_still_onboards_a_biped_with_toes(tmp_path):
    """A foot's second leaf (a toe link below the ankle) is the same limb, not a third leg."""
    from gaitref.onboarding.init import init_spec

    write_biped(tmp_path)
    urdf = tmp_path / "biped.urdf"
    toes = "".join(f'<link name="{s}_toe"><collision><origin xyz="0.06 0 -0.035"/><geometry><box size="0.02 0.06 '
                   f'0.01"/></geometry></collision></link><joint name="{s}_toe_joint" type="fixed"><parent '
                   f'link="{s}_ankle_roll_link"/><child link="{s}_toe"/></joint>' for s in ("left", "right"))
    urdf.write_text(urdf.read_text().replace("</robot>", toes + "</robot>"))
    text, _ = init_spec(urdf)
    assert 'left = ["left_hip_yaw"' in text


@pytest.mark.parametrize("case", ["binary", "not xml", "not a robot"])
def test_robot_init_of_an_unreadable_urdf_is_one_line(cli, tmp_path, case):
    urdf = tmp_path / "r.urdf"
    if case == "binary":
        binary_file(urdf)
    else:
        urdf.write_text({"not xml": "<robot name='x'><link", "not a robot": "<sdf><model/></sdf>"}[case])
    code, _, err = cli(["robot", "init", urdf, "--out", tmp_path / "r.toml"])
    assert_one_line_error(code, err, "URDF")
    assert not (tmp_path / "r.toml").exists()


# -- randomisation ranges ----------------------------------------------------------------------------

TINY_TRAIN = ["--envs", "4", "--steps", "2", "--hidden", "8,8", "--iterations", "1"]


@pytest.mark.parametrize(("line", "match"), [
    ("link_mass_scale = [0.0, 0.0]", "masses and inertias must stay positive"),
    ("link_mass_scale = [-0.5, 1.0]", "link_mass_scale"),
    ("kp_scale = [0.0, 1.0]", "stiffness"),
    ("kd_scale = [0.0, 1.0]", "damping"),
    ("motor_strength_scale = [0.0, 1.0]", "stall torque"),
    ("armature_scale = [0.0, 1.0]", "armature"),
    ("joint_friction_scale = [-0.1, 1.0]", "dry friction"),
    ("floor_friction = [0.0, 1.0]", "frictionless"),
    ("latency_s = [0.0, 0.5]", "latency_s"),
    ("latency_s = [0.001, 0.002]", "rounds to no delay"),
])
def test_physically_invalid_randomisation_is_refused_before_a_run_folder_exists(cli, tmp_path, line, match):
    from gaitref.authoring import reference
    from gaitref.authoring.gait import GaitParams
    from gaitref.robot import load_robot

    mos = load_robot("mos")
    ref = reference.save(reference.make_reference(mos, GaitParams.for_robot(mos.spec.gait_defaults, vx=0.4,
                                                                             cycles=3)), tmp_path / "ref.npz")
    (tmp_path / "rand.toml").write_text(line + "\n")
    run = tmp_path / "run"
    code, _, err = cli(["train", ref, "--randomization", tmp_path / "rand.toml", "--out", run, *TINY_TRAIN])
    assert_one_line_error(code, err, match)
    assert not run.exists()


def test_zero_dry_friction_is_valid():
    from rl.env.randomization import RandomizationConfig

    assert RandomizationConfig(joint_friction_scale=(0.0, 0.0)).enabled


# -- sweeps ------------------------------------------------------------------------------------------

SWEEP = """robot = "{robot}"
samples = 64
envs = 4
steps = 2
hidden = [8, 8]
[references.r]
vx = {vx}
cycles = 3
[tasks.t]
reference = "r"
target = [0.4, 0.0, 0.0]
weightings = ["ada"]
"""


@pytest.mark.parametrize(("robot", "vx", "match"), [("atlas", 0.4, "atlas"), ("mos", 3.0, "vx")])
@pytest.mark.parametrize("folder", ["new", "empty"])
def test_a_rejected_sweep_leaves_its_folder_as_it_found_it(cli, tmp_path, robot, vx, match, folder):
    spec = tmp_path / "s.toml"
    spec.write_text(SWEEP.format(robot=robot, vx=vx))
    out = tmp_path / "sweep"
    if folder == "empty":
        out.mkdir()
    code, _, err = cli(["sweep", "run", spec, "--out", out])
    assert_one_line_error(code, err, match)
    assert (out.is_dir() and not any(out.iterdir())) if folder == "empty" else not out.exists()


def test_new_folder_keeps_work_and_folders_it_did_not_make(tmp_path):
    """The mechanism under train and sweep: only what the failed command made is removed."""
    from gaitref.atomic import new_folder

    full = tmp_path / "full"
    full.mkdir()
    (full / "mine.txt").write_text("x")
    for path, keep in ((full, False), (tmp_path / "kept", True)):
        with pytest.raises(RuntimeError), new_folder(path, holds_work=lambda _p, k=keep: k):
            path.mkdir(exist_ok=True)
            (path / "new.txt").write_text("y")
            raise RuntimeError
    assert (full / "mine.txt").exists() and (full / "new.txt").exists()  # it held files before: untouched
    assert (tmp_path / "kept" / "new.txt").exists()  # it holds work
    with new_folder(tmp_path / "ok") as p:  # success keeps everything
        p.mkdir()
    assert (tmp_path / "ok").is_dir()


# -- play --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("phase", ["-5", "999999"])
def test_play_phase_out_of_the_cycle_is_an_error_naming_the_range(cli, tmp_path, phase):
    pytest.importorskip("onnxruntime")
    info = json.loads(SHIPPED_POLICY.with_name("policy.json").read_text())
    frames = info["reference_cycle_frames"]
    code, out, err = cli(["play", SHIPPED_POLICY, "--phase", phase, "--no-viewer", "--seconds", "0.1",
                          "--json", tmp_path / "p.json"])
    assert_one_line_error(code, err, f"0 to {frames - 1}")
    assert not (tmp_path / "p.json").exists()


def test_play_takes_the_last_frame_of_the_cycle():
    from gaitref.deploy.controller import check_phase
    from gaitref.errors import GaitrefError

    assert check_phase(29, 30) == 29
    with pytest.raises(GaitrefError, match="0 to 29"):
        check_phase(30, 30)
