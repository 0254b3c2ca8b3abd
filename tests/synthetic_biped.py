"""A small synthetic biped (URDF + spec) with switchable defects, for the onboarding tests.

``write_biped(folder, ...)`` writes ``biped.urdf``, ``biped.toml`` and any meshes, and returns the
spec's path. The robot: a 2 kg pelvis box and two legs of 5, 6 or 7 revolute joints (hip yaw,
roll, pitch, knee, ankle pitch, roll, and for 7 an ankle yaw), 0.15 m thigh and shank, a box foot.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

AXES = {"yaw": "0 0 1", "roll": "1 0 0", "pitch": "0 1 0"}


def write_stl(path: Path, vertices: np.ndarray, faces: np.ndarray) -> None:
    """A binary STL of triangles ``faces`` (indices) over ``vertices`` [m]."""
    from gaitref.simulation.urdf_import import binary_stl

    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(binary_stl(vertices[faces]))


def box_mesh(half: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray]:
    hx, hy, hz = half
    v = np.array([[x, y, z] for x in (-hx, hx) for y in (-hy, hy) for z in (-hz, hz)])
    f = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                  [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])
    return v, f


def _inertial(mass: float | None, inertia: float | None) -> str:
    if mass is None:
        return ""
    i = inertia if inertia is not None else 1e-4
    return (f'<inertial><origin xyz="0 0 0"/><mass value="{mass}"/>'
            f'<inertia ixx="{i}" iyy="{i}" izz="{i}" ixy="0" ixz="0" iyz="0"/></inertial>')


def write_biped(folder: Path, *, leg_joints: int = 6, foot_mesh: str | None = None, shank_mesh: str | None = None,
                bad_inertia: dict[str, tuple[float | None, float | None]] | None = None, gait: bool = True,
                sole_rpy: tuple[float, float, float] | None = None, foot_rpy: str = "0 0 0",
                backwards: bool = False, base_rpy: bool = True, limits: dict[str, tuple[float, float]] | None = None,
                foot_collision: bool = True) -> Path:
    """Write the biped into ``folder``; returns the spec path.

    Args:
        leg_joints: 5 (no hip yaw), 6 or 7 (plus an ankle yaw).
        foot_mesh / shank_mesh: collision mesh paths relative to ``folder`` (``.stl`` written here,
            other suffixes written as garbage-free placeholders), instead of primitive geometry.
        bad_inertia: link name -> (mass or None for no <inertial>, inertia diagonal) overrides.
        gait: write a complete [gait] table.
        sole_rpy: write the sole frames with this rpy.
        foot_rpy: rpy of the foot's collision geometry.
        limits: joint kind (``"ankle_pitch"``, ...) -> (lower, upper) [rad] instead of +-1.5 rad.
        foot_collision: False gives the feet their box as a <visual> only (no collision geometry).
        backwards: the same robot with the URDF's base frame turned by pi about z (its x axis points
            backwards, the left leg at -y, joint axes in the turned frames), written by hand; with
            ``base_rpy`` the spec says so (``base_rpy = [0, 0, pi]``).
    """
    flip = -1.0 if backwards else 1.0
    folder.mkdir(parents=True, exist_ok=True)
    bad = bad_inertia or {}
    names = {5: ["hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll"],
             6: ["hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll"],
             7: ["hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll", "ankle_yaw"]}[leg_joints]
    links = ['<link name="pelvis">' + _inertial(2.0, 0.01)
             + '<collision><geometry><box size="0.1 0.15 0.08"/></geometry></collision></link>']
    joints = []
    lim = {j: (limits or {}).get(j, (-1.5, 1.5)) for j in names}
    for side, y in (("left", 0.05 * flip), ("right", -0.05 * flip)):
        parent = "pelvis"
        for k, j in enumerate(names):
            child = f"{side}_{j}_link"
            kind = "pitch" if j in ("knee", "ankle_pitch", "hip_pitch") else j.split("_")[-1]
            axis = AXES[kind] if not backwards or kind == "yaw" else {"roll": "-1 0 0", "pitch": "0 -1 0"}[kind]
            xyz = f"0 {y} -0.05" if k == 0 else ("0 0 -0.15" if j in ("knee", "ankle_pitch") else "0 0 0")
            joints.append(f'<joint name="{side}_{j}" type="revolute"><parent link="{parent}"/>'
                          f'<child link="{child}"/><origin xyz="{xyz}"/><axis xyz="{axis}"/>'
                          f'<limit lower="{lim[j][0]}" upper="{lim[j][1]}" effort="10" velocity="10"/></joint>')
            geom = ""
            if j == "hip_pitch":
                geom = ('<collision><origin xyz="0 0 -0.075"/><geometry><cylinder radius="0.02" length="0.12"/>'
                        '</geometry></collision>')
            elif j == "knee":
                shape = (f'<mesh filename="{shank_mesh}"/>' if shank_mesh
                         else '<cylinder radius="0.02" length="0.12"/>')
                geom = f'<collision><origin xyz="0 0 -0.075"/><geometry>{shape}</geometry></collision>'
            elif k == len(names) - 1:  # the foot
                shape = f'<mesh filename="{foot_mesh}"/>' if foot_mesh else '<box size="0.12 0.06 0.02"/>'
                tag = "collision" if foot_collision else "visual"
                geom = (f'<{tag}><origin xyz="{0.01 * flip:g} 0 -0.03" rpy="{foot_rpy}"/><geometry>{shape}'
                        f'</geometry></{tag}>')
            mass, inertia = bad.get(child, (0.3, 1e-4))
            links.append(f'<link name="{child}">{_inertial(mass, inertia)}{geom}</link>')
            parent = child
    (folder / "biped.urdf").write_text('<?xml version="1.0"?>\n<robot name="biped">\n' + "\n".join(links + joints)
                                       + "\n</robot>\n")
    for rel, half in ((foot_mesh, (0.06, 0.03, 0.01)), (shank_mesh, (0.02, 0.02, 0.06))):
        if rel and "degenerate" in rel:  # a 3 micrometre cube: MuJoCo's "mesh volume is too small"
            write_stl(folder / rel, *box_mesh((1.5e-6, 1.5e-6, 1.5e-6)))
        elif rel and rel.endswith(".stl"):
            write_stl(folder / rel, *box_mesh(half))
        elif rel:
            (folder / rel).parent.mkdir(parents=True, exist_ok=True)
            (folder / rel).write_text("<COLLADA/>")  # not a mesh MuJoCo (or trimesh) can read
    foot = f"{names[-1]}_link"
    if backwards and sole_rpy is None:
        sole_rpy = (0.0, 0.0, 3.141592653589793)  # the foot links are turned like the base: the soles point forward
    rpy = f"\nrpy = {list(sole_rpy)}" if sole_rpy is not None else ""
    legs = {s: [f"{s}_{j}" for j in names] for s in ("left", "right")}
    sole_x = f"{0.01 * flip:g}"
    turned = "\nbase_rpy = [0.0, 0.0, 3.141592653589793]" if backwards and base_rpy else ""
    text = f'''name = "biped"
urdf = "biped.urdf"
base_link = "pelvis"{turned}
fall_height = 0.2

[feet]
left = "left_sole"
right = "right_sole"

[frames.left_sole]
parent = "left_{foot}"
xyz = [{sole_x}, 0.0, -0.04]{rpy}

[frames.right_sole]
parent = "right_{foot}"
xyz = [{sole_x}, 0.0, -0.04]{rpy}

[legs]
left = {legs["left"]}
right = {legs["right"]}

[nominal]
left_hip_pitch = -0.3
left_knee = 0.6
left_ankle_pitch = -0.3
right_hip_pitch = -0.3
right_knee = 0.6
right_ankle_pitch = -0.3

[[actuators]]
joints = ["*"]
kp = 50.0
kd = 1.0
'''
    if gait:
        text += ("\n[gait]\nstep_period = 0.3\ndouble_support = 0.2\nswing_height = 0.03\nbody_height = 0.34\n"
                 "foot_spacing = 0.1\n")
    spec = folder / "biped.toml"
    spec.write_text(text)
    return spec


def write_quadruped(folder: Path) -> Path:
    """Write ``quadruped.urdf`` (a 4 kg trunk box and four legs of hip roll, hip pitch and knee, 0.15 m
    thigh and shank, a sphere foot, legs at +-0.15 m x and +-0.08 m y) into ``folder``; returns its path."""
    folder.mkdir(parents=True, exist_ok=True)
    links = ['<link name="trunk">' + _inertial(4.0, 0.02)
             + '<collision><geometry><box size="0.4 0.2 0.08"/></geometry></collision></link>']
    joints = []
    corners = {"FL": (0.15, 0.08), "FR": (0.15, -0.08), "RL": (-0.15, 0.08), "RR": (-0.15, -0.08)}
    for leg, (x, y) in corners.items():
        parent = "trunk"
        for j, axis, xyz in (("hip", "1 0 0", f"{x} {y} 0"), ("thigh", "0 1 0", "0 0 0"),
                             ("calf", "0 1 0", "0 0 -0.15")):
            child = f"{leg}_{j}_link"
            joints.append(f'<joint name="{leg}_{j}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
                          f'<origin xyz="{xyz}"/><axis xyz="{axis}"/>'
                          '<limit lower="-1.5" upper="1.5" effort="10" velocity="10"/></joint>')
            geom = ('<collision><origin xyz="0 0 -0.15"/><geometry><sphere radius="0.02"/></geometry></collision>'
                    if j == "calf" else "")
            links.append(f'<link name="{child}">{_inertial(0.3, 1e-4)}{geom}</link>')
            parent = child
    path = folder / "quadruped.urdf"
    path.write_text('<?xml version="1.0"?>\n<robot name="quadruped">\n' + "\n".join(links + joints) + "\n</robot>\n")
    return path
