"""Robots: a URDF plus a small TOML spec, loaded into Pinocchio.

The spec names what the toolkit needs (base link, sole frames, leg joints, imitated joints,
nominal posture, fall height, PD gains and joint dynamics, gait defaults). The URDF is the
one source of kinematics, inertia and limits; :mod:`gaitref.simulation.scene` builds the MuJoCo model
from the same files.

Built-in robots: ``mos`` (the paper's 20-DoF humanoid, ``robots/mos``) and ``g1`` (Unitree G1
from the ``example-robot-data`` package, spec in ``robots/g1``). Any other robot:
``load_robot("path/to/spec.toml")``.
"""

from __future__ import annotations

import fnmatch
import functools
import hashlib
import math
import os
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from gaitref.errors import RobotSpecError
from gaitref.servos import CONTINUOUS_TORQUE_SHARE, ServoModel, servo_model
from gaitref.validate import number_problem, read_toml, string_list_problem, unknown_keys_problem


def _robots_dir() -> Path:
    here = Path(__file__).resolve().parent
    installed = here / "robots"  # wheel: robots/ is packaged as gaitref/robots
    return installed if installed.is_dir() else here.parent / "robots"  # source checkout


ROBOTS_DIR = _robots_dir()
BUILTIN_ROBOTS = ("mos", "g1")
ERD_PREFIX = "example-robot-data:"

_SPEC_KEYS = {
    "name", "urdf", "base_link", "base_rpy", "fall_height", "feet", "legs", "imitation", "nominal",
    "actuators", "gait", "frames",
}
_GAIT_KEYS = {"step_period", "double_support", "swing_height", "body_height", "foot_spacing"}
_ACTUATOR_KEYS = {"joints", "kp", "kd", "armature", "frictionloss", "envelope", "effort", "velocity", "servo",
                  "voltage"}
#: Keys a servo model sets (:mod:`gaitref.servos`): a group that names a servo does not give them too.
_SERVO_SETS = ("armature", "frictionloss", "envelope", "effort", "velocity")
ENVELOPES = ("linear", "none")


@dataclass(frozen=True)
class ActuatorGroup:
    """PD gains and joint dynamics shared by a group of joints.

    Attributes:
        patterns: shell-style joint-name patterns (``"*_hip_roll"``).
        kp: position gain [N m/rad].
        kd: velocity gain [N m s/rad].
        armature: reflected rotor inertia [kg m^2].
        frictionloss: dry joint friction [N m].
        envelope: ``"linear"``: the servo torque-speed envelope (torque falls linearly from the URDF
            effort limit at rest to zero at the URDF velocity limit); ``"none"``: full torque at any speed.
        effort, velocity: stall torque [N m] and no-load speed [rad/s] for joints whose URDF gives none
            (0: use the URDF's).
        servo: an identified servo model (:mod:`gaitref.servos`); when set, it gives the stall torque,
            no-load speed, armature, friction and the passive damping (back-EMF + viscous) instead of the
            fields above and the URDF's limits; ``kd`` is then only what the controller adds.
    """

    patterns: tuple[str, ...]
    kp: float
    kd: float
    armature: float
    frictionloss: float
    envelope: str = "linear"
    effort: float = 0.0
    velocity: float = 0.0
    servo: ServoModel | None = None


@dataclass(frozen=True)
class ExtraFrame:
    """A frame the URDF lacks (e.g. a sole frame), fixed in ``parent`` at ``xyz`` [m], rotated by ``rpy``
    [rad] (URDF convention: roll, pitch, yaw about the parent's fixed x, y, z axes)."""

    name: str
    parent: str
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    #: A contact box for a foot the URDF gives no collision geometry: full sizes (x, y, z) [m] in this frame,
    #: the box's bottom face centred on the frame (the scene adds it to ``parent``'s body).
    contact_box: tuple[float, float, float] | None = None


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
    #: Orientation (roll, pitch, yaw [rad], URDF convention) of the URDF's base link in gaitref's base frame
    #: (x forward, y left, z up): e.g. (0, 0, pi) for a URDF whose base x axis points backwards.
    base_rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)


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


def _numbers(table: dict[str, Any], where: str, problems: list[str]) -> dict[str, float]:
    """The entries of a table of numbers as floats; each non-number is a problem."""
    out = {}
    for k, v in table.items():
        p = number_problem(f"{where} {k}", v)
        if p:
            problems.append(p)
        else:
            out[k] = float(v)
    return out


def _table(raw: dict[str, Any], key: str, problems: list[str], *, required: bool = True) -> dict[str, Any]:
    value = raw.get(key)
    if value is None:
        if required:
            problems.append(f"missing [{key}] table")
        return {}
    if not isinstance(value, dict):
        problems.append(f"{key} must be a table ([{key}]), got {type(value).__name__}")
        return {}
    return value


def _string(table: dict[str, Any], key: str, where: str, problems: list[str]) -> str:
    value = table.get(key)
    if value is None:
        problems.append(f"{where}missing key {key!r}")
        return ""
    if not isinstance(value, str) or not value:
        problems.append(f"{where}{key} must be a non-empty string (got {value!r})")
        return ""
    return value


def _number(table: dict[str, Any], key: str, where: str, problems: list[str], lo: float | None = None, *,
            lo_open: bool = False, default: float | None = None) -> float:
    if key not in table:
        if default is None:
            problems.append(f"{where}missing key {key!r}")
            return 1.0
        return default
    problem = number_problem(f"{where}{key}", table[key], lo, lo_open=lo_open)
    if problem:
        problems.append(problem)
        return 1.0
    return float(table[key])


def _names(table: dict[str, Any], key: str, where: str, problems: list[str]) -> tuple[str, ...]:
    if key not in table:
        problems.append(f"{where}missing key {key!r}")
        return ()
    problem = string_list_problem(f"{where}{key}", table[key])
    if problem:
        problems.append(problem)
        return ()
    return tuple(table[key])


def _servo(group: dict[str, Any], where: str, path: Path, problems: list[str]) -> ServoModel | None:
    """The servo model an [[actuators]] group names (``servo``, optional ``voltage`` [V]), or None."""
    if "servo" not in group:
        if "voltage" in group:
            problems.append(f"{where}voltage needs a servo")
        return None
    name = group["servo"]
    if not isinstance(name, str):
        problems.append(f"{where}servo must be a model name or a BAM parameter file (got {name!r})")
        return None
    both = [k for k in _SERVO_SETS if k in group]
    if both:
        problems.append(f"{where}names servo {name!r}, which sets {', '.join(both)}: give one or the other")
    voltage = None
    if "voltage" in group:
        voltage = _number(group, "voltage", where, problems, 0.0, lo_open=True)
    try:
        return servo_model(name, path.parent, voltage_v=voltage if voltage else None)
    except RobotSpecError as e:
        problems.append(f"{where}{e}")
        return None


def _parse_spec(raw: dict[str, Any], path: Path) -> tuple[dict[str, Any], list[str]]:
    """Every field of a spec file, type- and range-checked; returns the values and *all* problems."""
    problems: list[str] = []
    p = unknown_keys_problem("top level", raw, _SPEC_KEYS)
    if p:
        problems.append(p)
    out: dict[str, Any] = {
        "name": _string(raw, "name", "", problems), "urdf": _string(raw, "urdf", "", problems),
        "base_link": _string(raw, "base_link", "", problems),
        "fall_height": _number(raw, "fall_height", "", problems, 0.0, lo_open=True),
    }
    base_rpy = raw.get("base_rpy", [0.0, 0.0, 0.0])
    if (not isinstance(base_rpy, list) or len(base_rpy) != 3
            or any(number_problem("x", x, -2 * math.pi, 2 * math.pi) for x in base_rpy)):
        problems.append(f"base_rpy must be three angles roll, pitch, yaw in [-2 pi, 2 pi] rad (got {base_rpy!r})")
        base_rpy = [0.0, 0.0, 0.0]
    out["base_rpy"] = tuple(float(x) for x in base_rpy)
    feet = _table(raw, "feet", problems)
    if feet:
        p = unknown_keys_problem("[feet]", feet, {"left", "right"})
        problems += [p] if p else []
    out["left_sole"] = _string(feet, "left", "[feet] ", problems) if feet else ""
    out["right_sole"] = _string(feet, "right", "[feet] ", problems) if feet else ""
    legs = _table(raw, "legs", problems)
    if legs:
        p = unknown_keys_problem("[legs]", legs, {"left", "right"})
        problems += [p] if p else []
    out["left_leg"] = _names(legs, "left", "[legs] ", problems) if legs else ()
    out["right_leg"] = _names(legs, "right", "[legs] ", problems) if legs else ()
    if legs and out["left_leg"] and out["right_leg"] and len(out["left_leg"]) != len(out["right_leg"]):
        problems.append("[legs] left and right must list the same number of joints")
    imitation = _table(raw, "imitation", problems, required=False)
    p = unknown_keys_problem("[imitation]", imitation, {"joints"})
    problems += [p] if p else []
    joints = imitation.get("joints", "legs")
    if joints == "legs":
        out["imitated"] = out["left_leg"] + out["right_leg"]
    else:
        p = string_list_problem("[imitation] joints", joints)
        if p:
            problems.append(p + ' (or "legs")')
        out["imitated"] = () if p else tuple(joints)
    out["nominal"] = _numbers(_table(raw, "nominal", problems, required=False), "[nominal]", problems)
    groups = []
    actuators = raw.get("actuators")
    if not isinstance(actuators, list) or not actuators or not all(isinstance(g, dict) for g in actuators):
        problems.append("[[actuators]] must be one or more tables of joints, kp, kd")
        actuators = []
    for i, g in enumerate(actuators):
        where = f"[[actuators]] #{i + 1} "
        p = unknown_keys_problem(where.strip(), g, _ACTUATOR_KEYS)
        problems += [p] if p else []
        groups.append(ActuatorGroup(
            patterns=_names(g, "joints", where, problems), kp=_number(g, "kp", where, problems, 0.0, lo_open=True),
            kd=_number(g, "kd", where, problems, 0.0),
            armature=_number(g, "armature", where, problems, 0.0, default=0.0),
            frictionloss=_number(g, "frictionloss", where, problems, 0.0, default=0.0),
            effort=_number(g, "effort", where, problems, 0.0, default=0.0),
            velocity=_number(g, "velocity", where, problems, 0.0, default=0.0),
            envelope=g.get("envelope", "linear") if g.get("envelope", "linear") in ENVELOPES else "linear",
            servo=_servo(g, where, path, problems),
        ))
        if g.get("envelope", "linear") not in ENVELOPES:
            problems.append(f"{where}envelope must be one of {', '.join(ENVELOPES)} (got {g['envelope']!r})")
    out["actuators"] = tuple(groups)
    gait = _table(raw, "gait", problems, required=False)
    p = unknown_keys_problem("[gait]", gait, _GAIT_KEYS)
    problems += [p] if p else []
    out["gait_defaults"] = _numbers({k: v for k, v in gait.items() if k in _GAIT_KEYS}, "[gait]", problems)
    frames = []
    for name, f in _table(raw, "frames", problems, required=False).items():
        where = f"[frames.{name}] "
        if not isinstance(f, dict):
            problems.append(f"{where.strip()} must be a table with parent and xyz")
            continue
        p = unknown_keys_problem(where.strip(), f, {"parent", "xyz", "rpy", "contact_box"})
        problems += [p] if p else []
        vectors = {}
        for key, unit in (("xyz", "[m]"), ("rpy", "[rad]")):
            v = f.get(key, [0.0, 0.0, 0.0])
            if not isinstance(v, list) or len(v) != 3 or any(number_problem("x", x) for x in v):
                problems.append(f"{where}{key} must be a list of three numbers {unit} (got {v!r})")
                v = [0.0, 0.0, 0.0]
            vectors[key] = tuple(float(x) for x in v)
        box = f.get("contact_box")
        if box is not None and (not isinstance(box, list) or len(box) != 3 or any(number_problem("x", x) for x in box)
                                or not all(x > 0 for x in box)):
            problems.append(f"{where}contact_box must be a list of three positive sizes [m] (got {box!r})")
            box = None
        frames.append(ExtraFrame(name, _string(f, "parent", where, problems), vectors["xyz"], vectors["rpy"],
                                 tuple(float(x) for x in box) if box is not None else None))
    out["extra_frames"] = tuple(frames)
    return out, problems


def load_robot_spec(name_or_path: str | Path) -> RobotSpec:
    """Read and validate a robot spec by built-in name or path (``.toml`` file or its folder).

    Every problem of the file (unknown keys, wrong types, out-of-range values) is listed in one error.
    """
    return spec_from_document(*read_spec_document(name_or_path))


def read_spec_document(name_or_path: str | Path) -> tuple[Path, dict[str, Any]]:
    """The spec file's path and its TOML document, unvalidated; a :class:`RobotSpecError` when the name is
    unknown or the file cannot be read as TOML (missing, a folder, binary, invalid syntax)."""
    path = _resolve_spec_path(name_or_path)
    if path.is_dir():
        raise RobotSpecError(f"robot spec {path} is a folder, not a .toml file")
    return path, read_toml(path, RobotSpecError, "robot spec")


def spec_from_document(path: Path, raw: dict[str, Any]) -> RobotSpec:
    """The :class:`RobotSpec` of TOML document ``raw`` read from ``path``; every problem in one error."""
    v, problems = _parse_spec(raw, path)
    if problems:
        raise RobotSpecError(f"{path}: {len(problems)} problem{'s' if len(problems) > 1 else ''}: "
                             + "; ".join(problems))
    urdf_s = v["urdf"]
    if urdf_s.startswith(ERD_PREFIX):
        erd = example_robot_data_dir()
        urdf_path = erd / urdf_s[len(ERD_PREFIX):]
        package_dirs: tuple[Path, ...] = (erd.parent.parent,)
    else:
        urdf_path = (path.parent / urdf_s).resolve()
        package_dirs = (urdf_path.parent,)
    if not urdf_path.is_file():
        raise RobotSpecError(f"{path}: URDF {urdf_path} does not exist")
    return RobotSpec(
        name=v["name"], spec_path=path, urdf_path=urdf_path, package_dirs=package_dirs, base_link=v["base_link"],
        fall_height=v["fall_height"], left_sole=v["left_sole"], right_sole=v["right_sole"],
        left_leg=v["left_leg"], right_leg=v["right_leg"], imitated=v["imitated"], nominal=v["nominal"],
        actuators=v["actuators"], gait_defaults=v["gait_defaults"], extra_frames=v["extra_frames"],
        base_rpy=v["base_rpy"],
    )


@contextmanager
def _captured_stderr() -> Iterator[list[str]]:
    """Capture what C++ libraries (urdfdom) print on file descriptor 2; yields a list filled on exit."""
    captured: list[str] = []
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        os.dup2(tmp.fileno(), 2)
        try:
            yield captured
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            captured.extend(tmp.read().decode(errors="replace").split())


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
            with _captured_stderr():  # urdfdom prints its parse errors itself
                if any(spec.base_rpy):  # the base link re-expressed in gaitref's base frame (x forward, z up)
                    from gaitref.urdf import reoriented_urdf_text

                    model = pin.buildModelFromXML(reoriented_urdf_text(spec.urdf_path, spec.base_link, spec.base_rpy),
                                                  pin.JointModelFreeFlyer())
                else:
                    model = pin.buildModelFromUrdf(str(spec.urdf_path), pin.JointModelFreeFlyer())
        except (RuntimeError, ValueError) as e:
            raise RobotSpecError(f"Pinocchio cannot load {spec.urdf_path}: {' '.join(str(e).split())}") from e
        for fr in spec.extra_frames:
            if model.existFrame(fr.name):
                raise RobotSpecError(f"{spec.spec_path}: [frames.{fr.name}] is already a link or frame of the URDF: "
                                     "name it in [feet] directly, or choose another name")
            if not model.existFrame(fr.parent):
                raise RobotSpecError(f"{spec.spec_path}: frame parent {fr.parent!r} is not a link of the URDF")
            parent = model.frames[model.getFrameId(fr.parent)]
            placement = parent.placement * pin.SE3(pin.rpy.rpyToMatrix(*fr.rpy), np.array(fr.xyz))
            if fr.parent == spec.base_link and any(spec.base_rpy):  # given in the URDF's own base frame
                placement = parent.placement * pin.SE3(pin.rpy.rpyToMatrix(*spec.base_rpy), np.zeros(3)) * pin.SE3(
                    pin.rpy.rpyToMatrix(*fr.rpy), np.array(fr.xyz))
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
        viscous = np.zeros(self.nj)
        #: The servo model of each joint, None where its group gives numbers instead.
        self.servos: list[ServoModel | None] = []
        envelope = np.zeros(self.nj, dtype=bool)  # a servo model is a linear envelope too
        for i, n in enumerate(names):
            group = next((g for g in spec.actuators if any(fnmatch.fnmatchcase(n, p) for p in g.patterns)), None)
            if group is None:
                raise RobotSpecError(f"{spec.spec_path}: joint {n!r} matches no [[actuators]] group")
            self.kp[i], self.kd[i] = group.kp, group.kd
            self.servos.append(group.servo)
            if group.servo is not None:
                servo = group.servo
                self.armature[i], self.frictionloss[i] = servo.armature_kgm2, servo.coulomb_friction_nm
                self.tau_max[i], self.v_max[i] = servo.stall_torque_nm, servo.no_load_speed_radps
                viscous[i], envelope[i] = servo.viscous_friction_nms, True
                continue
            self.armature[i], self.frictionloss[i] = group.armature, group.frictionloss
            envelope[i] = group.envelope == "linear"
            if not self.tau_max[i] > 0 and group.effort > 0:  # the URDF gives no limit: the spec's
                self.tau_max[i] = group.effort
            if not self.v_max[i] > 0 and group.velocity > 0:
                self.v_max[i] = group.velocity
        if np.any(self.tau_max <= 0) or np.any(self.v_max <= 0):
            bad = [names[i] for i in np.flatnonzero((self.tau_max <= 0) | (self.v_max <= 0))]
            raise RobotSpecError(f"{spec.urdf_path}: joints without effort/velocity limits: {bad}; give them in their "
                                 "[[actuators]] group (effort = N m, velocity = rad/s)")
        #: [gait] values the spec leaves out, derived from the robot's geometry (:func:`gait_from_geometry`)
        missing = _GAIT_KEYS - set(spec.gait_defaults)
        self.gait_from_geometry = ({k: v for k, v in gait_from_geometry(self).items() if k in missing}
                                   if missing else {})
        self.spec = replace(spec, gait_defaults={**self.gait_from_geometry, **spec.gait_defaults})
        #: Back-EMF damping kt^2 / R = stall torque / no-load speed [N m s/rad] (0 where the envelope is "none").
        self.back_emf_damping = np.where(envelope, self.tau_max / self.v_max, 0.0)
        #: Passive joint damping [N m s/rad]: the back-EMF plus a servo model's viscous friction. With the PD
        #: clipped to +-tau_s, the available torque is then tau_s (1 - qdot / w_0) when motoring.
        self.joint_damping = self.back_emf_damping + viscous
        #: Torque each servo can hold without overheating [N m]: :data:`gaitref.servos.CONTINUOUS_TORQUE_SHARE`
        #: of its stall torque (a servo model's as well: its stall torque is ``tau_max``).
        self.continuous_torque = CONTINUOUS_TORQUE_SHARE * self.tau_max

    @property
    def name(self) -> str:
        return self.spec.name

    def motor_torque(self, actuator_torque: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """The torque the motors' current makes [N m], ``(..., nj)``: the PD's (duty x stall, what MuJoCo's
        actuator applies) minus the back-EMF's ``back_emf_damping x qd`` [rad/s]; what heats a servo."""
        return actuator_torque - self.back_emf_damping * qd

    @cached_property
    def model_hash(self) -> str:
        """SHA-256 of the URDF and spec files (and of servo parameters read from other files): identifies the
        exact model a reference was made for."""
        h = hashlib.sha256()
        h.update(self.spec.urdf_path.read_bytes())
        h.update(self.spec.spec_path.read_bytes())
        for group in self.spec.actuators:
            if group.servo is not None and group.servo.source.endswith(".json"):
                h.update(repr(group.servo).encode())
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


def leg_length(robot: Robot) -> float:
    """Height of the hip joints above the soles at the nominal posture [m] (the mean of both legs)."""
    import pinocchio as pin

    q = robot.standing_configuration()
    pin.framesForwardKinematics(robot.model, robot.data, q)
    soles = np.array([robot.data.oMf[f].translation for f in robot.sole_frame_ids])
    hips = [robot.data.oMi[robot.model.getJointId(leg[0])].translation
            for leg in (robot.spec.left_leg, robot.spec.right_leg)]
    return float(np.mean([h[2] - s[2] for h, s in zip(hips, soles, strict=True)]))


@functools.cache
def _mos_scale() -> tuple[float, float, float]:
    """MOS's leg length [m], step period [s] and swing height [m]: the scale of the geometric defaults
    (MOS's gait is hand-set, in ``robots/mos/mos.toml``)."""
    mos = Robot(load_robot_spec("mos"))
    return leg_length(mos), mos.spec.gait_defaults["step_period"], mos.spec.gait_defaults["swing_height"]


def gait_from_geometry(robot: Robot) -> dict[str, float]:
    """Gait defaults from the robot's legs at its nominal posture, scaled from MOS's hand-set gait.

    With the leg length L (hip joint height above the soles) and MOS's (L_mos = 0.342 m, its step period
    0.3 s and swing height 0.04 m, read from its spec): step period x sqrt(L / L_mos) (equal Froude number;
    rounded to 0.01 s), swing height x L / L_mos, double support 0.2, body height 2 % of L below the
    standing height (a slight crouch, so that IK keeps the knees off their stretch), foot spacing the
    soles' lateral distance. For MOS and the G1 this gives within 0.02 s / 2 mm of their hand-written specs.
    """
    import pinocchio as pin

    leg = leg_length(robot)
    if not leg > 0:
        raise RobotSpecError(f"{robot.spec.spec_path}: the hips are not above the soles at the nominal posture "
                             f"(leg length {leg:.3f} m): check [feet] and the base orientation")
    q = robot.standing_configuration()
    pin.framesForwardKinematics(robot.model, robot.data, q)
    soles = np.array([robot.data.oMf[f].translation for f in robot.sole_frame_ids])
    mos_leg, mos_period, mos_swing = _mos_scale()
    ratio = leg / mos_leg
    return {
        "step_period": max(0.08, round(mos_period * ratio ** 0.5, 2)),
        "double_support": 0.2,
        "swing_height": round(mos_swing * ratio, 4),
        "body_height": round(float(q[2]) - 0.02 * leg, 4),
        "foot_spacing": round(float(abs(soles[0, 1] - soles[1, 1])), 4),
    }


def load_robot(name_or_path: str | Path = "mos") -> Robot:
    """Load a built-in robot (``"mos"``, ``"g1"``) or one described by a spec ``.toml``."""
    return Robot(load_robot_spec(name_or_path))
