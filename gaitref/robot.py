"""Robots: a URDF plus a small TOML spec, loaded into Pinocchio.

The spec names what the toolkit needs (base link, sole frames, leg joints, imitated joints,
nominal posture, fall height, PD gains and joint dynamics, gait defaults). The URDF is the
one source of kinematics, inertia and limits; :mod:`gaitref.scene` builds the MuJoCo model
from the same files.

Built-in robots: ``mos`` (the paper's 20-DoF humanoid, ``robots/mos``) and ``g1`` (Unitree G1
from the ``example-robot-data`` package, spec in ``robots/g1``). Any other robot:
``load_robot("path/to/spec.toml")``.
"""

from __future__ import annotations

import fnmatch
import hashlib
import tomllib
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from gaitref.errors import RobotSpecError


def _robots_dir() -> Path:
    here = Path(__file__).resolve().parent
    installed = here / "robots"  # wheel: robots/ is packaged as gaitref/robots
    return installed if installed.is_dir() else here.parent / "robots"  # source checkout


ROBOTS_DIR = _robots_dir()
BUILTIN_ROBOTS = ("mos", "g1")
ERD_PREFIX = "example-robot-data:"

_SPEC_KEYS = {
    "name", "urdf", "base_link", "fall_height", "feet", "legs", "imitation", "nominal",
    "actuators", "gait", "frames",
}
_GAIT_KEYS = {"step_period", "double_support", "swing_height", "body_height", "foot_spacing"}
_ACTUATOR_KEYS = {"joints", "kp", "kd", "armature", "frictionloss"}


@dataclass(frozen=True)
class ActuatorGroup:
    """PD gains and joint dynamics shared by a group of joints.

    Attributes:
        patterns: shell-style joint-name patterns (``"*_hip_roll"``).
        kp: position gain [N m/rad].
        kd: velocity gain [N m s/rad].
        armature: reflected rotor inertia [kg m^2].
        frictionloss: dry joint friction [N m].
    """

    patterns: tuple[str, ...]
    kp: float
    kd: float
    armature: float
    frictionloss: float


@dataclass(frozen=True)
class ExtraFrame:
    """A frame the URDF lacks (e.g. a sole frame), fixed in ``parent`` at ``xyz`` [m]."""

    name: str
    parent: str
    xyz: tuple[float, float, float]


@dataclass(frozen=True)
class RobotSpec:
    """What gaitref needs to know about a robot beyond its URDF (see ``robots/mos/mos.toml``)."""

    name: str
    spec_path: Path
    urdf_path: Path
    package_dirs: tuple[Path, ...]
    base_link: str
    fall_height: float
    left_sole: str
    right_sole: str
    left_leg: tuple[str, ...]
    right_leg: tuple[str, ...]
    imitated: tuple[str, ...]
    nominal: dict[str, float]
    actuators: tuple[ActuatorGroup, ...]
    gait_defaults: dict[str, float]
    extra_frames: tuple[ExtraFrame, ...] = field(default=())


def example_robot_data_dir() -> Path:
    """Folder ``.../share/example-robot-data/robots`` of the installed example-robot-data."""
    import importlib.metadata

    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError as e:
        raise RobotSpecError("package example-robot-data is not installed") from e
    for f in dist.files or ():
        if str(f).endswith("share/example-robot-data/package.xml"):
            return Path(dist.locate_file(f)).parent / "robots"
    raise RobotSpecError("example-robot-data is installed but its robots folder was not found")


def _resolve_spec_path(name_or_path: str | Path) -> Path:
    s = str(name_or_path)
    if s in BUILTIN_ROBOTS:
        return ROBOTS_DIR / s / f"{s}.toml"
    p = Path(s)
    if p.is_dir():
        candidates = sorted(p.glob("*.toml"))
        if len(candidates) != 1:
            raise RobotSpecError(f"robot folder {p} must hold exactly one spec .toml (found {len(candidates)})")
        return candidates[0]
    if p.suffix == ".toml":
        return p
    raise RobotSpecError(
        f"unknown robot {s!r}: use one of {', '.join(BUILTIN_ROBOTS)} or a path to a robot spec .toml"
    )


def _need(d: dict[str, Any], key: str, where: str) -> Any:
    if key not in d:
        raise RobotSpecError(f"{where}: missing key {key!r}")
    return d[key]


def load_robot_spec(name_or_path: str | Path) -> RobotSpec:
    """Read and validate a robot spec by built-in name or path (``.toml`` file or its folder)."""
    path = _resolve_spec_path(name_or_path)
    try:
        raw = tomllib.loads(path.read_text())
    except FileNotFoundError as e:
        raise RobotSpecError(f"robot spec {path} does not exist") from e
    except (OSError, tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise RobotSpecError(f"cannot read robot spec {path}: {e}") from e
    where = str(path)
    unknown = set(raw) - _SPEC_KEYS
    if unknown:
        raise RobotSpecError(f"{where}: unknown keys {sorted(unknown)} (valid: {sorted(_SPEC_KEYS)})")

    urdf_s = str(_need(raw, "urdf", where))
    if urdf_s.startswith(ERD_PREFIX):
        erd = example_robot_data_dir()
        urdf_path = erd / urdf_s[len(ERD_PREFIX):]
        package_dirs: tuple[Path, ...] = (erd.parent.parent,)
    else:
        urdf_path = (path.parent / urdf_s).resolve()
        package_dirs = (urdf_path.parent,)
    if not urdf_path.is_file():
        raise RobotSpecError(f"{where}: URDF {urdf_path} does not exist")

    feet = _need(raw, "feet", where)
    legs = _need(raw, "legs", where)
    left_leg = tuple(_need(legs, "left", where + " [legs]"))
    right_leg = tuple(_need(legs, "right", where + " [legs]"))
    if len(left_leg) != len(right_leg) or not left_leg:
        raise RobotSpecError(f"{where}: [legs] left and right must list the same, non-zero number of joints")
    imitation = raw.get("imitation", {}).get("joints", "legs")
    imitated = left_leg + right_leg if imitation == "legs" else tuple(imitation)

    groups = []
    for i, g in enumerate(_need(raw, "actuators", where)):
        bad = set(g) - _ACTUATOR_KEYS
        if bad:
            raise RobotSpecError(f"{where}: [[actuators]] #{i + 1}: unknown keys {sorted(bad)}")
        try:
            group = ActuatorGroup(
                patterns=tuple(g["joints"]), kp=float(g["kp"]), kd=float(g["kd"]),
                armature=float(g.get("armature", 0.0)), frictionloss=float(g.get("frictionloss", 0.0)),
            )
        except KeyError as e:
            raise RobotSpecError(f"{where}: [[actuators]] #{i + 1}: missing key {e}") from e
        if group.kp <= 0 or group.kd < 0 or group.armature < 0 or group.frictionloss < 0:
            raise RobotSpecError(f"{where}: [[actuators]] #{i + 1}: kp must be > 0 and kd, armature, friction >= 0")
        groups.append(group)

    gait = dict(_need(raw, "gait", where))
    bad = set(gait) - _GAIT_KEYS
    if bad:
        raise RobotSpecError(f"{where}: [gait]: unknown keys {sorted(bad)} (valid: {sorted(_GAIT_KEYS)})")

    frames = tuple(
        ExtraFrame(name, str(_need(f, "parent", f"{where} [frames.{name}]")),
                   tuple(float(x) for x in f.get("xyz", (0.0, 0.0, 0.0))))  # type: ignore[arg-type]
        for name, f in raw.get("frames", {}).items()
    )
    fall = float(_need(raw, "fall_height", where))
    if fall <= 0:
        raise RobotSpecError(f"{where}: fall_height must be > 0 m (got {fall})")
    return RobotSpec(
        name=str(_need(raw, "name", where)), spec_path=path, urdf_path=urdf_path,
        package_dirs=package_dirs, base_link=str(_need(raw, "base_link", where)), fall_height=fall,
        left_sole=str(_need(feet, "left", where)), right_sole=str(_need(feet, "right", where)),
        left_leg=left_leg, right_leg=right_leg, imitated=imitated,
        nominal={k: float(v) for k, v in raw.get("nominal", {}).items()},
        actuators=tuple(groups), gait_defaults={k: float(v) for k, v in gait.items()},
        extra_frames=frames,
    )


class Robot:
    """A robot loaded into Pinocchio with a free-flyer root, plus its spec as arrays.

    Joint arrays (``q_min``, ``kp``, ...) have one entry per actuated joint, in the order of
    :attr:`joint_names` (Pinocchio's order). Pinocchio configurations are
    ``[x, y, z, qx, qy, qz, qw, joints...]``.
    """

    def __init__(self, spec: RobotSpec) -> None:
        import pinocchio as pin

        self.spec = spec
        try:
            model = pin.buildModelFromUrdf(str(spec.urdf_path), pin.JointModelFreeFlyer())
        except (RuntimeError, ValueError) as e:
            raise RobotSpecError(f"Pinocchio cannot load {spec.urdf_path}: {e}") from e
        for fr in spec.extra_frames:
            if not model.existFrame(fr.parent):
                raise RobotSpecError(f"{spec.spec_path}: frame parent {fr.parent!r} is not a link of the URDF")
            parent = model.frames[model.getFrameId(fr.parent)]
            placement = parent.placement * pin.SE3(np.eye(3), np.array(fr.xyz))
            model.addFrame(pin.Frame(fr.name, parent.parentJoint, model.getFrameId(fr.parent),
                                     placement, pin.FrameType.OP_FRAME))
        self.model = model
        self.data = model.createData()
        names = [model.names[i] for i in range(2, model.njoints)]
        if any(model.joints[i].nv != 1 for i in range(2, model.njoints)):
            raise RobotSpecError(f"{spec.urdf_path}: only revolute and prismatic joints are supported")
        self.joint_names: tuple[str, ...] = tuple(names)
        self.nj = len(names)
        index = {n: i for i, n in enumerate(names)}
        for frame in (spec.base_link, spec.left_sole, spec.right_sole):
            if not model.existFrame(frame):
                raise RobotSpecError(f"{spec.spec_path}: frame {frame!r} is not in the model")
        for j in (*spec.left_leg, *spec.right_leg, *spec.imitated, *spec.nominal):
            if j not in index:
                raise RobotSpecError(
                    f"{spec.spec_path}: joint {j!r} is not in the URDF (joints: {', '.join(names)})"
                )
        self.base_frame_id = model.getFrameId(spec.base_link)
        self.sole_frame_ids = (model.getFrameId(spec.left_sole), model.getFrameId(spec.right_sole))
        self.leg_index = np.array([[index[j] for j in spec.left_leg], [index[j] for j in spec.right_leg]])
        self.imitated_index = np.array([index[j] for j in spec.imitated])
        self.q_min = model.lowerPositionLimit[7:].copy()
        self.q_max = model.upperPositionLimit[7:].copy()
        self.v_max = model.velocityLimit[6:].copy()
        self.tau_max = model.effortLimit[6:].copy()
        self.q_nominal = np.zeros(self.nj)
        for j, v in spec.nominal.items():
            self.q_nominal[index[j]] = v
        outside = (self.q_nominal < self.q_min) | (self.q_nominal > self.q_max)
        if outside.any():
            raise RobotSpecError(f"{spec.spec_path}: nominal posture outside joint limits for "
                                 f"{[names[i] for i in np.flatnonzero(outside)]}")
        self.kp, self.kd, self.armature, self.frictionloss = (np.zeros(self.nj) for _ in range(4))
        for i, n in enumerate(names):
            group = next((g for g in spec.actuators if any(fnmatch.fnmatchcase(n, p) for p in g.patterns)), None)
            if group is None:
                raise RobotSpecError(f"{spec.spec_path}: joint {n!r} matches no [[actuators]] group")
            self.kp[i], self.kd[i] = group.kp, group.kd
            self.armature[i], self.frictionloss[i] = group.armature, group.frictionloss
        if np.any(self.tau_max <= 0) or np.any(self.v_max <= 0):
            bad = [names[i] for i in np.flatnonzero((self.tau_max <= 0) | (self.v_max <= 0))]
            raise RobotSpecError(f"{spec.urdf_path}: joints without effort/velocity limits: {bad}")

    @property
    def name(self) -> str:
        return self.spec.name

    @cached_property
    def model_hash(self) -> str:
        """SHA-256 of the URDF and spec files: identifies the exact model a reference was made for."""
        h = hashlib.sha256()
        h.update(self.spec.urdf_path.read_bytes())
        h.update(self.spec.spec_path.read_bytes())
        return "sha256:" + h.hexdigest()

    def configuration(self, base_pos: np.ndarray, base_quat_xyzw: np.ndarray, q_joints: np.ndarray) -> np.ndarray:
        """Pinocchio configuration ``(7 + nj,)`` from a base position [m], quaternion and joints [rad]."""
        return np.concatenate([base_pos, base_quat_xyzw, q_joints])

    def sole_poses(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World positions ``(2, 3)`` [m] and rotations ``(2, 3, 3)`` of the left and right soles."""
        import pinocchio as pin

        pin.framesForwardKinematics(self.model, self.data, q)
        frames = [self.data.oMf[f] for f in self.sole_frame_ids]
        return np.array([f.translation for f in frames]), np.array([f.rotation for f in frames])

    def standing_configuration(self) -> np.ndarray:
        """Nominal posture with the base placed so that the lower sole touches z = 0."""
        q = self.configuration(np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0]), self.q_nominal)
        pos, _ = self.sole_poses(q)
        q[2] = -pos[:, 2].min()
        return q


def load_robot(name_or_path: str | Path = "mos") -> Robot:
    """Load a built-in robot (``"mos"``, ``"g1"``) or one described by a spec ``.toml``."""
    return Robot(load_robot_spec(name_or_path))
