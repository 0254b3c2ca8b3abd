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


def rpy_matrix(rpy: tuple[float, float, float]) -> np.ndarray:
    """URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def matrix_rpy(R: np.ndarray) -> tuple[float, float, float]:
    """Inverse of :func:`rpy_matrix` (pitch in [-pi/2, pi/2])."""
    pitch = float(np.arctan2(-R[2, 0], np.hypot(R[0, 0], R[1, 0])))
    if abs(abs(pitch) - np.pi / 2) < 1e-9:  # gimbal lock: put it all in yaw
        return 0.0, pitch, float(np.arctan2(-R[0, 1], R[1, 1]))
    return float(np.arctan2(R[2, 1], R[2, 2])), pitch, float(np.arctan2(R[1, 0], R[0, 0]))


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
