"""A URDF's base link re-expressed in gaitref's base frame (x forward, y left, z up).

Some URDFs' root link has its x axis pointing backwards (or z not up). gaitref's IK, scene, observations
and commands assume the base frame points forward, so a spec gives ``base_rpy``: the orientation of
the URDF's base link frame ``b`` in gaitref's base frame ``g`` (``R_gb``, URDF roll-pitch-yaw). The
URDF is then rewritten so that the base link's own frame *is* ``g``: every ``<origin>`` expressed in
``b`` (the joints whose parent is the base link, and the base link's inertial, collision and visual
elements) becomes ``T_gb * origin``. Nothing else moves: the robot is the same rigid body tree, its
joint angles mean the same, and both Pinocchio and MuJoCo load the rewritten text.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np

from gaitref.errors import RobotSpecError


def read_urdf_xml(urdf_path: str | Path) -> ET.Element:
    """The root element of the URDF at ``urdf_path``; a one-line :class:`RobotSpecError` when the file
    cannot be read or is not XML (missing, a folder, binary, truncated), never a decoding error."""
    from gaitref.validate import read_file_bytes

    path = Path(urdf_path)
    data = read_file_bytes(path, RobotSpecError, "URDF")
    try:
        root = ET.fromstring(data)
    except (ET.ParseError, UnicodeDecodeError, ValueError) as e:
        raise RobotSpecError(f"URDF {path} is not valid XML: {' '.join(str(e).split())}") from None
    if root.tag != "robot":
        raise RobotSpecError(f"URDF {path}: the root element is <{root.tag}>, not <robot>")
    return root


def read_urdf_robot(urdf_path: str | Path) -> Any:
    """The URDF's links and joints as yourdfpy's dataclasses (``yourdfpy.Robot``: ``links`` with their
    inertial, visuals and collisions, ``joints`` with type, parent, child, axis and limit), meshes not loaded;
    :func:`read_urdf_xml` first, so that an unreadable file gets its one-line :class:`RobotSpecError`."""
    import yourdfpy

    read_urdf_xml(urdf_path)
    try:
        return yourdfpy.URDF.load(str(urdf_path), build_scene_graph=False, build_collision_scene_graph=False,
                                  load_meshes=False, load_collision_meshes=False).robot
    except Exception as e:  # noqa: BLE001 - yourdfpy raises KeyError, ValueError, lxml errors for malformed URDFs
        raise RobotSpecError(f"URDF {urdf_path}: yourdfpy cannot read it: {' '.join(str(e).split())}") from None


def rpy_matrix(rpy: tuple[float, float, float]) -> np.ndarray:
    """URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll), rotations about the fixed x, y, z axes (scipy's
    extrinsic ``"xyz"``)."""
    from scipy.spatial.transform import Rotation

    return Rotation.from_euler("xyz", np.asarray(rpy, dtype=float)).as_matrix()


def matrix_rpy(R: np.ndarray) -> tuple[float, float, float]:
    """Inverse of :func:`rpy_matrix` (pitch in [-pi/2, pi/2]; at gimbal lock all of the turn is in yaw)."""
    import warnings

    from scipy.spatial.transform import Rotation

    with warnings.catch_warnings():  # gimbal lock: scipy says so, and sets roll to zero (all of it in yaw)
        warnings.simplefilter("ignore", UserWarning)
        roll, pitch, yaw = Rotation.from_matrix(np.asarray(R, dtype=float)).as_euler("xyz")
    return float(roll), float(pitch), float(yaw)


def _floats(text: str | None, what: str) -> np.ndarray:
    try:
        v = np.array([float(x) for x in (text or "0 0 0").split()])
    except ValueError:
        raise RobotSpecError(f"URDF origin {what}={text!r} is not three numbers") from None
    if v.shape != (3,):
        raise RobotSpecError(f"URDF origin {what}={text!r} is not three numbers")
    return v


def _premultiply(element: ET.Element, R: np.ndarray) -> None:
    """``element``'s ``<origin>`` becomes (R, 0) * origin (an absent origin is the identity)."""
    origin = element.find("origin")
    if origin is None:
        origin = ET.SubElement(element, "origin")
    xyz = R @ _floats(origin.get("xyz"), "xyz")
    rpy = matrix_rpy(R @ rpy_matrix(tuple(_floats(origin.get("rpy"), "rpy"))))
    origin.set("xyz", " ".join(f"{x:.12g}" for x in xyz))
    origin.set("rpy", " ".join(f"{x:.12g}" for x in rpy))


def reorient_base(root: ET.Element, base_link: str, base_rpy: tuple[float, float, float]) -> None:
    """Rewrite the URDF tree ``root`` in place so that ``base_link``'s frame is gaitref's base frame."""
    R = rpy_matrix(base_rpy)
    link = next((lk for lk in root.iter("link") if lk.get("name") == base_link), None)
    if link is None:
        raise RobotSpecError(f"base_rpy: the URDF has no link {base_link!r}")
    if any(j.find("child") is not None and j.find("child").get("link") == base_link for j in root.iter("joint")):
        raise RobotSpecError(f"base_rpy: {base_link!r} is not the URDF's root link")
    for tag in ("inertial", "collision", "visual"):
        for el in link.findall(tag):
            _premultiply(el, R)
    for joint in root.iter("joint"):
        parent = joint.find("parent")
        if parent is not None and parent.get("link") == base_link:
            _premultiply(joint, R)


def reoriented_urdf_text(urdf_path: Path, base_link: str, base_rpy: tuple[float, float, float]) -> str:
    """The URDF at ``urdf_path`` with its base re-expressed (:func:`reorient_base`), as text."""
    root = read_urdf_xml(urdf_path)
    reorient_base(root, base_link, base_rpy)
    return ET.tostring(root, encoding="unicode")
