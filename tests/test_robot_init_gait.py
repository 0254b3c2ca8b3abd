"""``gaitref robot init`` on robots its first version could not onboard without a hand edit: a gait the
default cannot reach (a narrow ankle), feet without collision geometry, a collision mesh MuJoCo rejects,
a URDF modelled with y up, and the robots it must refuse (3-joint legs, arms only)."""

from __future__ import annotations

import pytest
from synthetic_biped import write_biped

from gaitref.errors import RobotSpecError
from gaitref.onboarding.check import check_robot
from gaitref.onboarding.init import init_spec
from gaitref.robot import load_robot


def _init(tmp_path, **kw):
    write_biped(tmp_path, gait=False, **kw)
    text, notes = init_spec(tmp_path / "biped.urdf", spec_dir=tmp_path)
    out = tmp_path / "init.toml"
    out.write_text(text)
    return out, text, notes


def test_a_narrow_ankle_gets_a_searched_gait_that_check_finds_ready(tmp_path):
    """The ankle pitch bends the foot up by 0.6 rad at most (Romeo's: 0.52): the geometric default's swing
    is out of reach (the first version wrote no [gait] and robot check said IK cannot step in place)."""
    out, text, notes = _init(tmp_path, limits={"ankle_pitch": (-0.6, 1.5), "knee": (-0.3, 2.0)})
    assert "\n[gait]\n" in text and "Found by `gaitref robot init`" in text
    gait = load_robot(out).spec.gait_defaults
    from gaitref.robot import gait_from_geometry

    default = gait_from_geometry(load_robot(out))
    assert gait != default  # not the geometric default, which IK cannot reach
    rep = check_robot(out)
    assert rep.ready, (rep.verdict, rep.problems)
    assert all(lo < hi for lo, hi in rep.ranges.values())  # non-empty reachable ranges
    assert rep.ranges["vx"][1] > 0.05


def test_a_gait_no_shape_reaches_names_the_joint_limit(tmp_path):
    """An ankle that bends the foot up by 0.35 rad at most: no shape is reached with a margin; no [gait], and
    the note and robot check name the ankle's limit."""
    out, text, notes = _init(tmp_path, limits={"ankle_pitch": (-0.35, 1.5), "knee": (-0.3, 2.0)})
    assert "\n[gait]\n" not in text
    assert any("no gait shape works" in n and "ankle_pitch's lower limit (-0.350 rad)" in n for n in notes), notes
    rep = check_robot(out)
    assert not rep.ready and any("ankle_pitch's lower limit" in p for p in rep.problems), rep.problems


def test_the_default_gait_is_kept_when_it_works(tmp_path):
    out, text, notes = _init(tmp_path)
    assert "the geometric default (shape 1 of" in text
    from gaitref.robot import gait_from_geometry

    robot = load_robot(out)
    assert robot.spec.gait_defaults == pytest.approx(gait_from_geometry(robot), abs=1e-4)


@pytest.mark.parametrize("visual", [True, False])
def test_feet_without_collision_geometry_get_a_contact_box(tmp_path, visual):
    """The foot box is a <visual> only (sized from it) or absent (sized from the leg length); the first version
    left the feet unable to touch the floor (robot check: NOT READY)."""
    out, text, notes = _init(tmp_path, foot_collision=False)
    if not visual:
        urdf = tmp_path / "biped.urdf"
        import re

        urdf.write_text(re.sub(r"<visual>.*?</visual>", "", urdf.read_text()))
        text, notes = init_spec(urdf, spec_dir=tmp_path)
        out.write_text(text)
    assert text.count("contact_box = [") == 2
    assert any("no collision geometry" in n and ("bounding box of its visual" in n) == visual for n in notes), notes
    if visual:  # the visual foot box (0.12 x 0.06 x 0.02 m) 0.03 m below the ankle, 0.01 m forward
        assert 'xyz = [0.0100, 0.0000, -0.0400]' in text and "contact_box = [0.1200, 0.0600, 0.0200]" in text
    rep = check_robot(out, reach=False)
    assert rep.ready, (rep.verdict, rep.problems)
    import mujoco

    from gaitref.simulation.scene import SceneIndex, build_model

    model = build_model(load_robot(out))
    left, right = SceneIndex(model, load_robot(out)).foot_geoms
    assert len(left) == len(right) == 1 and model.geom_type[left[0]] == mujoco.mjtGeom.mjGEOM_BOX


def test_a_spec_contact_box_must_be_three_positive_sizes(tmp_path):
    spec = write_biped(tmp_path)
    sole = "xyz = [0.01, 0.0, -0.04]"
    spec.write_text(spec.read_text().replace(sole, sole + "\ncontact_box = [0.1, 0]", 1))
    with pytest.raises(RobotSpecError, match="contact_box must be a list of three positive sizes"):
        load_robot(spec)


def test_a_collision_mesh_mujoco_rejects_is_repaired_and_said(tmp_path):
    """A shank mesh of a 3 micrometre cube: MuJoCo refuses it ("mesh volume is too small"), which stopped
    the first version's init; now it is left out (its convex hull has no volume either), with a note."""
    out, text, notes = _init(tmp_path, shank_mesh="meshes/shank_degenerate.stl")
    assert any("MuJoCo rejects" in n and "shank_degenerate.stl" in n for n in notes), notes
    rep = check_robot(out, reach=False)
    assert rep.ready, (rep.verdict, rep.problems)
    assert any("MuJoCo rejects" in n for n in rep.notes)


def test_a_urdf_with_y_up_is_turned_so_that_z_is_up(tmp_path):
    """The synthetic biped rewritten with y up (a human model's convention): its base gets a roll of pi/2."""
    import xml.etree.ElementTree as ET

    from gaitref.urdf import reorient_base

    write_biped(tmp_path, gait=False)
    root = ET.parse(tmp_path / "biped.urdf").getroot()
    reorient_base(root, "pelvis", (-1.5707963267948966, 0.0, 0.0))  # z up -> y up
    (tmp_path / "y_up.urdf").write_text(ET.tostring(root, encoding="unicode"))
    text, notes = init_spec(tmp_path / "y_up.urdf", spec_dir=tmp_path)
    assert any("up axis is not z" in n for n in notes), notes
    (tmp_path / "y_up.toml").write_text(text)
    robot = load_robot(tmp_path / "y_up.toml")
    assert robot.spec.base_rpy == pytest.approx((1.5707963267948966, 0.0, 0.0), abs=1e-9)
    assert robot.spec.left_leg[0].startswith("left_")
    rep = check_robot(tmp_path / "y_up.toml", reach=False)
    assert rep.ready, (rep.verdict, rep.problems)


def test_legs_of_three_joints_are_refused_with_the_reason(tmp_path):
    from synthetic_biped import write_quadruped

    urdf = write_quadruped(tmp_path)
    text = urdf.read_text()
    for leg in ("RL", "RR"):  # keep the front legs: a biped with hip roll, hip pitch and knee
        import re

        text = re.sub(rf'<link name="{leg}_[a-z]+_link">.*?</link>', "", text)
        text = re.sub(rf'<joint name="{leg}_[a-z]+".*?</joint>', "", text)
    urdf.write_text(text.replace("FL_", "left_").replace("FR_", "right_"))
    with pytest.raises(RobotSpecError, match="legs of 3 joints .* 5 to 7"):
        init_spec(urdf)


def test_a_torso_with_arms_only_is_not_a_biped(tmp_path):
    """Two arms hang from shoulders above the root link (example-robot-data's Alex): refused, naming them."""
    write_biped(tmp_path)
    text = (tmp_path / "biped.urdf").read_text()
    # the legs start 0.3 m above the pelvis: shoulders, not hips
    text = text.replace('origin xyz="0 0.05 -0.05"', 'origin xyz="0 0.05 0.3"').replace(
        'origin xyz="0 -0.05 -0.05"', 'origin xyz="0 -0.05 0.3"')
    (tmp_path / "arms.urdf").write_text(text)
    with pytest.raises(RobotSpecError, match="not a biped: no limb hangs from the base .* arms, not legs"):
        init_spec(tmp_path / "arms.urdf")
