"""A new biped from a URDF: each defect class that used to stop `check` or `make`, on a synthetic URDF."""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np
import pytest
from scenes import standing
from synthetic_biped import write_biped

from gaitref.authoring.gait import GaitParams
from gaitref.authoring.reference import make_reference
from gaitref.robot import gait_from_geometry, load_robot
from gaitref.simulation.scene import SceneIndex, build_model, place_on_floor, set_state
from gaitref.simulation.urdf_import import model_notes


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


def test_a_base_whose_x_axis_points_backwards_is_turned_by_base_rpy(tmp_path):
    """A URDF base frame with x backwards made IK miss by hundreds of mm: base_rpy turns it, and the robot
    then makes the same reference as the one whose base points forward."""
    from gaitref.errors import IKError, RobotSpecError

    fwd = load_robot(write_biped(tmp_path / "fwd"))
    turned = load_robot(write_biped(tmp_path / "turned", backwards=True))
    assert turned.spec.base_rpy[2] == pytest.approx(math.pi)
    p = GaitParams.for_robot(fwd.spec.gait_defaults, vx=0.2, cycles=2)
    ref_fwd, ref_turned = make_reference(fwd, p), make_reference(turned, p)
    np.testing.assert_allclose(ref_turned.joint_pos, ref_fwd.joint_pos, atol=1e-9)
    np.testing.assert_allclose(turned.standing_configuration(), fwd.standing_configuration(), atol=1e-9)
    bare = load_robot(write_biped(tmp_path / "bare", backwards=True, base_rpy=False))
    with pytest.raises(IKError, match=r"misses by [0-9]{2,}\.[0-9] mm"):
        make_reference(bare, p)
    spec = tmp_path / "turned" / "biped.toml"
    spec.write_text(spec.read_text().replace("base_rpy = [0.0, 0.0, 3.141592653589793]", 'base_rpy = [0, "pi", 0]'))
    with pytest.raises(RobotSpecError, match="base_rpy must be three angles"):
        load_robot(spec)


def test_the_turned_base_stands_and_faces_forward_in_mujoco(tmp_path):
    from gaitref.simulation.playback import play

    fwd = load_robot(write_biped(tmp_path / "fwd"))
    turned = load_robot(write_biped(tmp_path / "turned", backwards=True))
    p = GaitParams.for_robot(fwd.spec.gait_defaults, vx=0.2, cycles=2)
    runs = [play(r, make_reference(r, p), 1.0, hold_first=True) for r in (fwd, turned)]
    for tr in runs:
        assert tr.fall_index is None and abs(tr.base_rpy[-1, 2]) < 0.05  # stands, facing +x (not pi)
    np.testing.assert_allclose(runs[1].base_pos, runs[0].base_pos, atol=0.01)  # contacts differ in round-off only
    _, d, idx = standing(turned)
    for s in idx.sole_site:  # the sole sites point forward and up, as the Pinocchio sole frames do
        np.testing.assert_allclose(d.site_xmat[s].reshape(3, 3), np.eye(3), atol=1e-6)


def test_base_rpy_re_expresses_the_base_links_origins_and_base_frames(tmp_path):
    import xml.etree.ElementTree as ET

    import pinocchio as pin

    from gaitref.urdf import matrix_rpy, reorient_base, rpy_matrix

    rng = np.random.default_rng(0)
    for _ in range(20):
        rpy = tuple(rng.uniform(-3, 3, 3))
        np.testing.assert_allclose(rpy_matrix(matrix_rpy(rpy_matrix(rpy))), rpy_matrix(rpy), atol=1e-12)
        np.testing.assert_allclose(rpy_matrix(rpy), pin.rpy.rpyToMatrix(*rpy), atol=1e-12)
    root = ET.fromstring('<robot name="r"><link name="b"><inertial><origin xyz="0.1 0 0"/></inertial></link>'
                         '<link name="c"/><joint name="j" type="revolute"><parent link="b"/><child link="c"/>'
                         '<origin xyz="0.1 0.2 0.3" rpy="0.1 0.2 0.3"/><axis xyz="0 1 0"/></joint></robot>')
    R_gb = (0.0, 0.0, math.pi / 2)
    reorient_base(root, "b", R_gb)
    o = root.find("joint/origin")
    got = pin.SE3(rpy_matrix(tuple(float(x) for x in o.get("rpy").split())), np.array(o.get("xyz").split(), float))
    want = pin.SE3(rpy_matrix(R_gb), np.zeros(3)) * pin.SE3(rpy_matrix((0.1, 0.2, 0.3)), np.array([0.1, 0.2, 0.3]))
    np.testing.assert_allclose(got.homogeneous, want.homogeneous, atol=1e-9)
    np.testing.assert_allclose(np.array(root.find("link/inertial/origin").get("xyz").split(), float),
                               [0.0, 0.1, 0.0], atol=1e-12)
    # an extra frame on the base is given in the URDF's own base frame
    spec = write_biped(tmp_path, backwards=True)
    spec.write_text(spec.read_text() + '\n[frames.marker]\nparent = "pelvis"\nxyz = [0.05, 0.02, 0.0]\n')
    r = load_robot(spec)
    data = r.model.createData()
    pin.framesForwardKinematics(r.model, data, pin.neutral(r.model))
    np.testing.assert_allclose(data.oMf[r.model.getFrameId("marker")].translation, [-0.05, -0.02, 0.0], atol=1e-12)


def test_collada_meshes_are_read_in_metres_and_z_up(tmp_path, monkeypatch):
    """trimesh keeps a COLLADA file's raw coordinates; URDF tools (assimp) apply <unit> and <up_axis>: an iCub
    foot came out turned 90 degrees (long sideways) and the robot tipped over."""
    trimesh = pytest.importorskip("trimesh")
    pytest.importorskip("collada")
    from gaitref.simulation.urdf_import import _converted_mesh

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    text = trimesh.exchange.dae.export_collada(trimesh.creation.box(extents=(0.1, 0.02, 0.3)))
    text = text.decode() if isinstance(text, bytes) else text
    assert "<up_axis>Y_UP</up_axis>" in text
    for up, unit, want in (("Y_UP", 1.0, (0.1, 0.3, 0.02)), ("Z_UP", 1.0, (0.1, 0.02, 0.3)),
                           ("Y_UP", 0.5, (0.05, 0.15, 0.01))):
        t = text.replace("<up_axis>Y_UP</up_axis>", f"<up_axis>{up}</up_axis>")
        if unit != 1.0:
            t = t.replace("<up_axis>", f'<unit meter="{unit}" name="half"/><up_axis>', 1)
        path = tmp_path / f"{up}_{unit}.dae"
        path.write_text(t)
        np.testing.assert_allclose(trimesh.load(_converted_mesh(path)).extents, want, atol=1e-9)
