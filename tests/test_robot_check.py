"""``gaitref robot check``: every problem at once, repairs, reach, standing test, a verdict to act on."""

from __future__ import annotations

import json

from synthetic_biped import write_biped

from gaitref.onboarding.check import check_robot, suggested_leg_kp


def test_mos_is_ready_with_its_reach(cli, tmp_path):
    code, out, err = cli(["robot", "check", "mos", "--json", tmp_path / "r.json"])
    assert code == 0, err
    assert out.startswith("READY")
    rep = json.loads((tmp_path / "r.json").read_text())
    assert rep["ready"] and rep["problems"] == [] and rep["standing"]["stands"]
    lo, hi = rep["ranges"]["vx"]
    assert -0.6 < lo < -0.5 and 0.5 < hi < 0.6  # the range `make` reports for MOS
    assert rep["ranges"]["body_height"][0] < 0.385 < rep["ranges"]["body_height"][1]


def test_every_spec_problem_is_listed_at_once(tmp_path):
    spec = write_biped(tmp_path)
    text = spec.read_text().replace("kp = 50.0", 'kp = "2k"')
    text = text.replace("fall_height = 0.2", "fall_height = 0.2\nmass = 3")
    spec.write_text(text)
    rep = check_robot(spec)
    assert not rep.ready and rep.verdict.startswith("NOT READY")
    assert len(rep.problems) == 1  # one error naming both problems of the file
    assert "kp" in rep.problems[0] and "mass" in rep.problems[0]


def test_a_joint_the_urdf_lacks_is_a_problem(tmp_path):
    spec = write_biped(tmp_path)
    spec.write_text(spec.read_text().replace("'left_knee'", "'left_kne'"))
    rep = check_robot(spec, reach=False)
    assert not rep.ready and "left_kne" in rep.problems[0]


def test_repairs_are_reported_and_the_repaired_robot_stands(tmp_path):
    # both knees (this light biped stands only just: an asymmetric inertia alone makes it drift 5 cm in 3 s)
    bad = {"left_knee_link": (0.3, 0.0), "right_knee_link": (0.3, 0.0)}
    spec = write_biped(tmp_path, bad_inertia=bad, foot_mesh="m/foot.stl")
    rep = check_robot(spec, reach=False)
    assert any("left_knee_link" in n and "right_knee_link" in n for n in rep.notes)
    assert rep.standing.stands and rep.ready, rep.verdict


def test_a_robot_too_soft_to_stand_gets_gains_to_try(tmp_path):
    spec = write_biped(tmp_path)
    spec.write_text(spec.read_text().replace("kp = 50.0", "kp = 0.3"))
    rep = check_robot(spec, reach=False)
    assert not rep.standing.stands
    assert rep.suggested_leg_kp is not None and f"kp >= {rep.suggested_leg_kp:.3g}" in rep.verdict
    # the suggestion works: with it the robot stands
    spec.write_text(spec.read_text().replace("kp = 0.3", f"kp = {rep.suggested_leg_kp:.3g}"))
    assert check_robot(spec, reach=False).standing.stands


def test_the_gain_rule_counts_the_pitch_joints_from_the_kinematics(mos):
    # MOS: hip, knee, ankle pitch in series; 5 kg at about 0.3 m
    assert suggested_leg_kp(mos, 5.0, 0.3) == 3 * 5.0 * 9.81 * 0.3


def test_feet_without_collision_and_geometry_in_the_floor_are_problems(tmp_path):
    """simple_humanoid's feet have no collision geometry: the robot was placed at -inf and diverged at once."""
    import re

    spec = write_biped(tmp_path)
    urdf = tmp_path / "biped.urdf"
    text = urdf.read_text()
    foot = re.compile(r'(<link name="(left|right)_ankle_roll_link">.*?)<collision>.*?</collision>(</link>)')
    urdf.write_text(foot.sub(r"\1\3", text))
    rep = check_robot(spec, reach=False)
    assert not rep.ready
    assert [p for p in rep.problems if "foot (left_sole) has no collision geometry" in p]
    assert [p for p in rep.problems if "foot (right_sole) has no collision geometry" in p]
    assert rep.standing is not None and abs(rep.standing.base_height_start_m) < 1.0  # placed by its soles, finite
    # a pelvis collision box reaching 0.5 m below it: in the floor from the start
    urdf.write_text(text.replace('<box size="0.1 0.15 0.08"/>', '<box size="0.1 0.15 1.6"/>', 1))
    rep = check_robot(spec, reach=False)
    assert [p for p in rep.problems if p.startswith("collision box of pelvis") and "below the feet" in p]
    # an inertia no link of this size has is a note
    urdf.write_text(text.replace('ixx="0.01" iyy="0.01" izz="0.01"', 'ixx="1" iyy="1" izz="1"', 1))
    rep = check_robot(spec, reach=False)
    assert [n for n in rep.notes if "implausible inertia" in n and "pelvis" in n]
