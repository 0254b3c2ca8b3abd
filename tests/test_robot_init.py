"""``gaitref robot init``: a first spec from a URDF alone, which ``robot check`` then finds ready."""

from __future__ import annotations

import pytest
from synthetic_biped import write_biped

from gaitref.onboarding.check import check_robot
from gaitref.robot import ROBOTS_DIR, example_robot_data_dir, load_robot


@pytest.mark.parametrize("kw", [{}, {"leg_joints": 5}, {"leg_joints": 7}, {"foot_mesh": "meshes/foot.stl"},
                                {"backwards": True}])
def test_init_then_check_is_ready_on_the_synthetic_biped(cli, tmp_path, kw):
    write_biped(tmp_path, **kw)
    out = tmp_path / "init.toml"
    code, stdout, err = cli(["robot", "init", tmp_path / "biped.urdf", "--out", out])
    assert code == 0, err
    robot = load_robot(out)
    n = kw.get("leg_joints", 6)
    assert robot.leg_index.shape == (2, n)
    assert robot.spec.left_leg[0].startswith("left_") and robot.spec.right_leg[-1].startswith("right_")
    assert robot.q_nominal[robot.joint_names.index("left_knee")] > 0.1  # crouched, the way the knee bends
    # a URDF base whose x axis points backwards is turned (the leg at +y is named right)
    assert robot.spec.base_rpy == ((0.0, 0.0, pytest.approx(3.141592653589793)) if kw.get("backwards") else (0, 0, 0))
    rep = check_robot(out, reach=False)
    assert rep.ready, (rep.verdict, rep.problems)


def test_the_sole_frame_is_the_middle_of_the_lowest_collision_geometry(tmp_path):
    from gaitref.onboarding.init import init_spec

    write_biped(tmp_path)
    text, _ = init_spec(tmp_path / "biped.urdf")
    # the foot box (0.12 x 0.06 x 0.02) sits 0.03 m below the ankle, 0.01 m forward: its bottom centre
    assert 'parent = "left_ankle_roll_link"\nxyz = [0.0100, 0.0000, -0.0400]' in text


def test_init_on_the_g1_urdf_matches_the_hand_written_spec(tmp_path):
    from gaitref.onboarding.init import init_spec

    urdf = example_robot_data_dir() / "g1_description" / "urdf" / "g1_29dof_rev_1_0.urdf"
    text, notes = init_spec(urdf, spec_dir=tmp_path)
    (tmp_path / "g1.toml").write_text(text)
    robot = load_robot(tmp_path / "g1.toml")
    hand = load_robot("g1")
    assert robot.spec.left_leg == hand.spec.left_leg and robot.spec.right_leg == hand.spec.right_leg
    assert 'xyz = [0.0350, -0.0000, -0.0350]' in text or 'xyz = [0.0350, 0.0000, -0.0350]' in text
    assert check_robot(tmp_path / "g1.toml", reach=False).ready


def test_a_urdf_frame_named_like_the_sole_is_not_redefined(tmp_path):
    """MOS's URDF has left_sole links already: the spec's frames get other names (a clash used to be a bug)."""
    from gaitref.onboarding.init import init_spec

    text, _ = init_spec(ROBOTS_DIR / "mos" / "mos.urdf", spec_dir=tmp_path)
    assert "[frames.gaitref_left_sole]" in text and 'left = "gaitref_left_sole"' in text


def test_a_spec_frame_that_clashes_with_the_urdf_is_a_clear_error(tmp_path):
    from gaitref.errors import RobotSpecError

    spec = write_biped(tmp_path)
    spec.write_text(spec.read_text().replace("[frames.left_sole]", "[frames.left_knee_link]")
                    .replace('left = "left_sole"', 'left = "left_knee_link"'))
    with pytest.raises(RobotSpecError, match="already a link or frame"):
        load_robot(spec)


def test_init_refuses_what_it_cannot_use(cli, tmp_path):
    one = tmp_path / "one.urdf"
    one.write_text('<robot name="x"><link name="a"/></robot>')
    code, _, err = cli(["robot", "init", one, "--out", tmp_path / "x.toml"])
    assert code == 2 and "no left leg" in err
    code, _, err = cli(["robot", "init", tmp_path / "missing.urdf", "--out", tmp_path / "x.toml"])
    assert code == 2 and "no such file" in err
    write_biped(tmp_path)
    (tmp_path / "x.toml").write_text("keep me")
    code, _, err = cli(["robot", "init", tmp_path / "biped.urdf", "--out", tmp_path / "x.toml"])
    assert code == 2 and "--force" in err
    assert (tmp_path / "x.toml").read_text() == "keep me"


def test_init_on_talos_stands_without_a_hand_edit(tmp_path):
    """A 90 kg humanoid from example-robot-data: the spec robot init writes stands in robot check
    (it needs more damping than kp / 50, which init finds by its standing test)."""
    from gaitref.onboarding.init import init_spec

    urdf = example_robot_data_dir() / "talos_data" / "robots" / "talos_reduced.urdf"
    text, notes = init_spec(urdf, spec_dir=tmp_path)
    (tmp_path / "talos.toml").write_text(text)
    rep = check_robot(tmp_path / "talos.toml", reach=False)
    assert rep.ready, rep.verdict
    assert any("kd = kp x" in n for n in notes)
