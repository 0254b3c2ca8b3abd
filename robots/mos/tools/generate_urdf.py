"""Generate ``robots/mos/mos.urdf`` from the published MOS specification.

This script is the derivation of the model: every length, mass and limit below is
either a published fact (paper, servo datasheets) or an assumption stated next to it
and repeated in ``robots/mos/README.md``. Run it after editing a number::

    python robots/mos/tools/generate_urdf.py

``tests/test_robot_model.py`` fails when the committed URDF and this script disagree.

Frames: x forward, y left, z up. Lengths [m], masses [kg], angles [rad].
At q = 0 the legs are straight, the soles touch z = 0 and the head top is at 0.58 m.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

# Servo limits from the paper's Table 1: stall torque [N m], no-load speed [rad/s]
# (55, 63 and 45 rev/min converted with 2*pi/60).
SERVOS = {
    "MX28": (2.5, 5.76),
    "MX64": (6.0, 6.60),
    "MX106": (8.4, 4.71),
}


@dataclass(frozen=True)
class Geom:
    kind: str  # "box" or "cylinder"
    size: tuple[float, ...]  # box: (x, y, z) full lengths; cylinder: (radius, length)
    xyz: tuple[float, float, float]


@dataclass(frozen=True)
class Link:
    name: str
    mass: float
    com: tuple[float, float, float]
    box: tuple[float, float, float]  # dimensions used for the inertia (solid box)
    geom: Geom | None


@dataclass(frozen=True)
class Joint:
    name: str
    kind: str  # "revolute" or "fixed"
    parent: str
    child: str
    xyz: tuple[float, float, float]
    axis: tuple[int, int, int] = (0, 0, 1)
    lower: float = 0.0
    upper: float = 0.0
    servo: str = ""


def box_inertia(m: float, d: tuple[float, float, float]) -> tuple[float, float, float]:
    x, y, z = d
    return (m * (y * y + z * z) / 12, m * (x * x + z * z) / 12, m * (x * x + y * y) / 12)


def build() -> tuple[list[Link], list[Joint]]:
    links: list[Link] = [
        # Trunk: frame, battery, computer and board -- the bulk of the non-servo mass.
        Link("trunk", 2.10, (0.0, 0.0, 0.03), (0.10, 0.14, 0.16),
             Geom("box", (0.10, 0.14, 0.16), (0.0, 0.0, 0.04))),
        Link("neck", 0.10, (0.0, 0.0, 0.01), (0.03, 0.03, 0.02), None),
        Link("head", 0.20, (0.0, 0.0, 0.03), (0.07, 0.08, 0.06),
             Geom("box", (0.07, 0.08, 0.06), (0.0, 0.0, 0.03))),
    ]
    joints: list[Joint] = [
        Joint("head_yaw", "revolute", "trunk", "neck", (0.0, 0.0, 0.095), (0, 0, 1), -1.57, 1.57, "MX28"),
        Joint("head_pitch", "revolute", "neck", "head", (0.0, 0.0, 0.02), (0, 1, 0), -0.8, 0.8, "MX28"),
    ]
    for side, s in (("left", 1.0), ("right", -1.0)):
        # Arm: shoulder pitch -> shoulder roll -> elbow, each an MX-28 (77 g) plus bracket.
        links += [
            Link(f"{side}_shoulder", 0.08, (0.0, 0.0, 0.0), (0.03, 0.03, 0.03), None),
            Link(f"{side}_upper_arm", 0.12, (0.0, 0.0, -0.045), (0.03, 0.03, 0.09),
                 Geom("cylinder", (0.015, 0.08), (0.0, 0.0, -0.045))),
            Link(f"{side}_forearm", 0.08, (0.0, 0.0, -0.045), (0.026, 0.026, 0.09),
                 Geom("cylinder", (0.013, 0.08), (0.0, 0.0, -0.045))),
        ]
        roll_lo, roll_hi = (-0.2, 1.6) if s > 0 else (-1.6, 0.2)
        joints += [
            Joint(f"{side}_shoulder_pitch", "revolute", "trunk", f"{side}_shoulder",
                  (0.0, s * 0.085, 0.09), (0, 1, 0), -3.0, 3.0, "MX28"),
            Joint(f"{side}_shoulder_roll", "revolute", f"{side}_shoulder", f"{side}_upper_arm",
                  (0.0, s * 0.02, 0.0), (1, 0, 0), roll_lo, roll_hi, "MX28"),
            Joint(f"{side}_elbow", "revolute", f"{side}_upper_arm", f"{side}_forearm",
                  (0.0, 0.0, -0.09), (0, 1, 0), -2.2, 0.1, "MX28"),
        ]
    for side, s in (("left", 1.0), ("right", -1.0)):
        # Leg, in the paper's order: hip roll (MX-106), hip pitch, knee yaw, knee pitch,
        # ankle pitch (MX-64), ankle roll (MX-106). Thigh 0.15 m, shank 0.15 m, ankle
        # height 0.035 m: hip pitch axis at 0.335 m with straight legs, ~0.32 m knees bent.
        links += [
            Link(f"{side}_hip_roll_link", 0.10, (0.0, 0.0, -0.01), (0.04, 0.03, 0.03), None),
            Link(f"{side}_thigh_upper", 0.25, (0.0, 0.0, -0.025), (0.04, 0.04, 0.05),
                 Geom("cylinder", (0.02, 0.05), (0.0, 0.0, -0.025))),
            Link(f"{side}_thigh_lower", 0.20, (0.0, 0.0, -0.05), (0.04, 0.04, 0.10),
                 Geom("box", (0.04, 0.04, 0.10), (0.0, 0.0, -0.05))),
            Link(f"{side}_shank", 0.20, (0.0, 0.0, -0.075), (0.04, 0.04, 0.15),
                 Geom("box", (0.04, 0.04, 0.13), (0.0, 0.0, -0.075))),
            Link(f"{side}_ankle_link", 0.12, (0.0, 0.0, 0.0), (0.03, 0.03, 0.03), None),
            Link(f"{side}_foot", 0.15, (0.01, 0.0, -0.025), (0.12, 0.06, 0.02),
                 Geom("box", (0.12, 0.06, 0.02), (0.01, 0.0, -0.025))),
            Link(f"{side}_sole", 0.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), None),
        ]
        hip_roll_lo, hip_roll_hi = (-0.3, 0.7) if s > 0 else (-0.7, 0.3)
        joints += [
            Joint(f"{side}_hip_roll", "revolute", "trunk", f"{side}_hip_roll_link",
                  (0.0, s * 0.045, -0.05), (1, 0, 0), hip_roll_lo, hip_roll_hi, "MX106"),
            Joint(f"{side}_hip_pitch", "revolute", f"{side}_hip_roll_link", f"{side}_thigh_upper",
                  (0.0, 0.0, -0.02), (0, 1, 0), -1.8, 0.6, "MX64"),
            Joint(f"{side}_knee_yaw", "revolute", f"{side}_thigh_upper", f"{side}_thigh_lower",
                  (0.0, 0.0, -0.05), (0, 0, 1), -0.8, 0.8, "MX64"),
            Joint(f"{side}_knee_pitch", "revolute", f"{side}_thigh_lower", f"{side}_shank",
                  (0.0, 0.0, -0.10), (0, 1, 0), -0.05, 2.3, "MX64"),
            Joint(f"{side}_ankle_pitch", "revolute", f"{side}_shank", f"{side}_ankle_link",
                  (0.0, 0.0, -0.15), (0, 1, 0), -1.2, 1.0, "MX64"),
            Joint(f"{side}_ankle_roll", "revolute", f"{side}_ankle_link", f"{side}_foot",
                  (0.0, 0.0, 0.0), (1, 0, 0), -0.6, 0.6, "MX106"),
            Joint(f"{side}_sole_fixed", "fixed", f"{side}_foot", f"{side}_sole", (0.0, 0.0, -0.035)),
        ]
    return links, joints


def _f(x: float) -> str:
    return f"{x:.6g}"


def _v(v: tuple[float, ...]) -> str:
    return " ".join(_f(x) for x in v)


def to_urdf(links: list[Link], joints: list[Joint]) -> str:
    out = [
        '<?xml version="1.0"?>',
        "<!-- Generated by robots/mos/tools/generate_urdf.py: edit that script, not this file. -->",
        '<robot name="mos">',
    ]
    for ln in links:
        out.append(f'  <link name="{ln.name}">')
        if ln.mass > 0:
            ixx, iyy, izz = box_inertia(ln.mass, ln.box)
            out += [
                "    <inertial>",
                f'      <origin xyz="{_v(ln.com)}" rpy="0 0 0"/>',
                f'      <mass value="{_f(ln.mass)}"/>',
                f'      <inertia ixx="{_f(ixx)}" ixy="0" ixz="0" iyy="{_f(iyy)}" iyz="0" izz="{_f(izz)}"/>',
                "    </inertial>",
            ]
        if ln.geom is not None:
            g = ln.geom
            shape = (
                f'<box size="{_v(g.size)}"/>'
                if g.kind == "box"
                else f'<cylinder radius="{_f(g.size[0])}" length="{_f(g.size[1])}"/>'
            )
            for tag in ("visual", "collision"):
                out += [
                    f"    <{tag}>",
                    f'      <origin xyz="{_v(g.xyz)}" rpy="0 0 0"/>',
                    f"      <geometry>{shape}</geometry>",
                    f"    </{tag}>",
                ]
        out.append("  </link>")
    for j in joints:
        out += [
            f'  <joint name="{j.name}" type="{j.kind}">',
            f'    <parent link="{j.parent}"/>',
            f'    <child link="{j.child}"/>',
            f'    <origin xyz="{_v(j.xyz)}" rpy="0 0 0"/>',
        ]
        if j.kind == "revolute":
            effort, velocity = SERVOS[j.servo]
            out += [
                f'    <axis xyz="{_v(j.axis)}"/>',
                f'    <limit lower="{_f(j.lower)}" upper="{_f(j.upper)}" '
                f'effort="{_f(effort)}" velocity="{_f(velocity)}"/>',
                f"    <!-- servo: {j.servo} -->",
            ]
        out.append("  </joint>")
    out.append("</robot>")
    return "\n".join(out) + "\n"


def main() -> None:
    path = Path(__file__).resolve().parents[1] / "mos.urdf"
    path.write_text(to_urdf(*build()))
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
