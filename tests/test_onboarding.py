"""A new biped from a URDF: each defect class that used to stop `check` or `make`, on a synthetic URDF."""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np
import pytest
from synthetic_biped import write_biped

from gaitref.gait import GaitParams
from gaitref.reference import make_reference
from gaitref.robot import gait_from_geometry, load_robot
from gaitref.scene import SceneIndex, build_model, model_notes, place_on_floor, set_state


@pytest.mark.parametrize("n", [5, 6, 7])
def test_legs_of_five_six_or_seven_joints_make_a_reference(tmp_path, n):
    """IK was written for 6x6 leg Jacobians ("could not broadcast (6,5) into (6,6)")."""
    robot = load_robot(write_biped(tmp_path, leg_joints=n))
    assert robot.leg_index.shape == (2, n)
    ref = make_reference(robot, GaitParams.for_robot(robot.spec.gait_defaults, vx=0.2, cycles=3))
    assert ref.meta["ik"]["residual_max"] < 1e-4
    sole, _ = robot.sole_poses(robot.configuration(ref.base_pos[-1], ref.base_quat_xyzw[-1], ref.joint_pos[-1]))
    np.testing.assert_allclose(sole[:, :2], ref.foot_pos[-1][:, :2], atol=1e-4)


def test_an_unreachable_foot_orientation_is_reported_in_degrees(tmp_path):
    """A 5-joint leg has no hip yaw: turning on the spot asks for a foot yaw it cannot reach."""
    from gaitref.errors import IKError

    robot = load_robot(write_biped(tmp_path, leg_joints=5))
    with pytest.raises(IKError, match=r"misses by .* mm and (?!0\.0 deg)[0-9.]+ deg; reachable wz"):
        make_reference(robot, GaitParams.for_robot(robot.spec.gait_defaults, wz=1.0, cycles=3))


def test_meshes_in_several_folders_are_each_resolved(tmp_path):
    """The MuJoCo import used one mesh folder, from the first filename= of the URDF."""
    spec = write_biped(tmp_path, foot_mesh="meshes_feet/foot.stl", shank_mesh="../other/shank.stl")
    robot = load_robot(spec)
    m = build_model(robot)
    assert m.nmesh == 2
    assert model_notes(robot) == []


def test_package_urls_resolve_against_the_package_folders(tmp_path):
    spec = write_biped(tmp_path, foot_mesh="meshes/foot.stl")
    urdf = tmp_path / "biped.urdf"
    urdf.write_text(urdf.read_text().replace('filename="meshes/foot.stl"', 'filename="package://biped/meshes/foot.stl"'))
    assert build_model(load_robot(spec)).nmesh == 1


def test_a_mesh_mujoco_cannot_read_is_left_out_and_said(tmp_path):
    """A COLLADA shank: converted with trimesh where it can, else left out, named in the notes; the
    model compiles either way (it used to fail on the first .dae)."""
    spec = write_biped(tmp_path, foot_mesh="meshes/foot.stl", shank_mesh="meshes/shank.dae")
    robot = load_robot(spec)
    m = build_model(robot)
    notes = " ".join(model_notes(robot))
    assert "shank.dae" in notes
    assert m.nmesh == 1  # the placeholder .dae is not a readable mesh in any case
    assert "left out" in notes


def test_a_missing_mesh_is_left_out_and_said(tmp_path):
    spec = write_biped(tmp_path, foot_mesh="meshes/foot.stl")
    (tmp_path / "meshes" / "foot.stl").unlink()
    robot = load_robot(spec)
    build_model(robot)
    assert any("not found" in n and "foot.stl" in n for n in model_notes(robot))


def test_links_with_invalid_inertia_are_repaired_and_listed(tmp_path):
    """MuJoCo refuses a moving body without mass or with a singular inertia, naming one body only."""
    bad = {"left_knee_link": (0.3, 0.0), "right_ankle_pitch_link": (None, None), "left_hip_roll_link": (0.0, 0.0)}
    robot = load_robot(write_biped(tmp_path, bad_inertia=bad))
    m = build_model(robot)
    notes = " ".join(model_notes(robot))
    for link in bad:
        assert link in notes
        b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, link)
        assert m.body_mass[b] > 0 and np.all(m.body_inertia[b] > 0)
    knee = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "left_knee_link")
    assert m.body_mass[knee] == pytest.approx(0.3)  # its own mass is kept
    import xml.etree.ElementTree as ET

    assert "3 link(s)" in notes and ET  # all of them, in one note


def test_a_missing_gait_table_comes_from_the_robots_geometry(tmp_path, cli):
    """A spec without [gait] used to take MOS's numbers silently; now they scale with the legs and are said."""
    spec = write_biped(tmp_path, gait=False)
    robot = load_robot(spec)
    g = robot.gait_from_geometry
    assert set(g) == {"step_period", "double_support", "swing_height", "body_height", "foot_spacing"}
    assert g["foot_spacing"] == pytest.approx(0.1)
    assert g["body_height"] < robot.standing_configuration()[2]
    code, out, err = cli(["make", "--robot", spec, "--vx", "0.2", "--out", tmp_path / "r.npz"])
    assert code == 0, err
    assert "from the robot's geometry" in err and "step_period" in err


def test_geometric_gait_defaults_agree_with_the_hand_written_specs(mos, g1):
    for robot in (mos, g1):
        g = gait_from_geometry(robot)
        spec = robot.spec.gait_defaults
        assert abs(g["step_period"] - spec["step_period"]) <= 0.021
        assert abs(g["swing_height"] - spec["swing_height"]) <= 0.002
        assert abs(g["body_height"] - spec["body_height"]) <= 0.002
        assert abs(g["foot_spacing"] - spec["foot_spacing"]) <= 0.001


def test_extra_frames_take_an_rpy(tmp_path):
    robot = load_robot(write_biped(tmp_path, sole_rpy=(0.0, 0.0, math.pi / 2)))
    _, R = robot.sole_poses(robot.configuration(np.zeros(3), np.array([0, 0, 0, 1.0]), np.zeros(robot.nj)))
    np.testing.assert_allclose(R[0], [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-12)


def test_a_mesh_foot_is_placed_on_its_lowest_vertex(tmp_path):
    """Placement used the mesh's bounding box: a tilted mesh foot started in the air."""
    robot = load_robot(write_biped(tmp_path, foot_mesh="meshes/foot.stl", foot_rpy="0.5 0.3 0"))
    m = build_model(robot)
    d = mujoco.MjData(m)
    idx = SceneIndex(m, robot)
    set_state(m, d, idx, np.array([0, 0, 1.0]), np.array([0, 0, 0, 1.0]), robot.q_nominal)
    place_on_floor(m, d, idx)
    lowest = np.inf
    for g in np.concatenate(idx.foot_geoms):
        if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH:
            k = m.geom_dataid[g]
            v = m.mesh_vert[m.mesh_vertadr[k]:m.mesh_vertadr[k] + m.mesh_vertnum[k]]
            lowest = min(lowest, float((d.geom_xpos[g] + v @ d.geom_xmat[g].reshape(3, 3).T)[:, 2].min()))
    assert abs(lowest) < 1e-9


def test_check_runs_on_the_mesh_footed_biped_and_it_stands(tmp_path, cli):
    spec = write_biped(tmp_path, foot_mesh="meshes/foot.stl", shank_mesh="meshes_b/shank.stl")
    code, out, err = cli(["make", "--robot", spec, "--vx", "0.2", "--cycles", "3", "--out", tmp_path / "r.npz"])
    assert code == 0, err
    code, out, err = cli(["check", tmp_path / "r.npz", "--robot", spec, "--json", tmp_path / "c.json"])
    assert code == 0, err
    import json

    rep = json.loads((tmp_path / "c.json").read_text())
    assert not rep["control_run"]["fell"], rep["control_run"]


def test_the_builtin_robots_need_no_repair(mos, g1):
    assert model_notes(mos) == [] and model_notes(g1) == []
    assert Path(mos.spec.urdf_path).is_file()


def test_an_ascii_stl_is_rewritten_as_binary(tmp_path):
    """MuJoCo reads binary STL only ("number of faces should be between 1 and 200000 ... ASCII file?")."""
    from synthetic_biped import box_mesh

    spec = write_biped(tmp_path, foot_mesh="meshes/foot.stl")
    v, f = box_mesh((0.06, 0.03, 0.01))
    lines = ["solid foot"]
    for tri in f:
        lines += ["facet normal 0 0 0", "outer loop", *(f"vertex {x} {y} {z}" for x, y, z in v[tri]), "endloop",
                  "endfacet"]
    (tmp_path / "meshes" / "foot.stl").write_text("\n".join([*lines, "endsolid foot"]) + "\n")
    robot = load_robot(spec)
    m = build_model(robot)
    assert m.nmesh == 1
    assert any("ASCII STL" in n and "foot.stl" in n for n in model_notes(robot))


def test_a_fixed_link_with_a_singular_inertia_is_repaired_too(tmp_path):
    """MuJoCo checks every body's inertia, also of links fixed to their parent (iCub's head)."""
    spec = write_biped(tmp_path)
    urdf = tmp_path / "biped.urdf"
    urdf.write_text(urdf.read_text().replace("</robot>", (
        '<link name="head"><inertial><mass value="0.5"/><inertia ixx="1e-3" iyy="-1e-3" izz="0" ixy="0" ixz="0" '
        'iyz="0"/></inertial></link><joint name="neck" type="fixed"><parent link="pelvis"/><child link="head"/>'
        '<origin xyz="0 0 0.1"/></joint></robot>')))
    robot = load_robot(spec)
    build_model(robot)
    assert any("head" in n for n in model_notes(robot))
