"""Play an exported policy the way a robot would: ONNX Runtime, one robot, a plain 50 Hz loop.

Nothing here imports torch or the training code. :class:`PolicyController` is the part a robot's
own control loop reuses (``examples/deploy_loop.py``): it reads ``policy.json`` and
``policy.onnx``, builds the observation from the robot's sensors exactly as training did (the
term order and sizes come from ``policy.json``), runs the network with ONNX Runtime and turns its
output into joint targets, advancing the reference phase one frame per control step.

:func:`play` runs that controller in a single-robot MuJoCo simulation with physics settings other
than training's (:data:`SIM_TO_SIM_PHYSICS`: a 2.5 ms step and 50 solver iterations instead of
5 ms and 4): the sim-to-sim check. It follows a command schedule and reports falls, tracking per
segment and the gait statistics of :mod:`gaitref.criterion`.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from gaitref.criterion import Samples, WalkReport, summarize
from gaitref.errors import GaitrefError
from gaitref.rotations import quat_rotate_inverse
from gaitref.simulation.scene import PhysicsConfig
from gaitref.validate import is_number, read_toml

#: The sim-to-sim setting: PD at 400 Hz and a converged constraint solver (training: 200 Hz, 4 iterations).
SIM_TO_SIM_PHYSICS = PhysicsConfig(timestep=0.0025, control_dt=0.02, solver_iterations=50, ls_iterations=50)
#: Training's physics for a policy.json written before it recorded ``training_physics``.
LEGACY_TRAINING_PHYSICS = PhysicsConfig(solver_iterations=4, ls_iterations=4)
#: Longest play [s] and most schedule segments.
MAX_PLAY_S = 3600.0
MAX_SEGMENTS = 1000

#: Observation terms this player can build from a robot's sensors (names as in ``policy.json``).
KNOWN_TERMS = ("base_ang_vel", "projected_gravity", "command", "joint_pos", "joint_vel", "last_action", "phase")


class PlayerError(GaitrefError):
    """A policy folder, ``policy.json``, ``policy.onnx`` or command schedule that cannot be played."""


@dataclass(frozen=True)
class PolicyInfo:
    """What ``policy.json`` says about a policy (see ``docs/robustness.md`` for the fields).

    Attributes:
        robot: robot name; model_hash: hash of the model it was trained on.
        joint_names: joints in action and observation order.
        q_nominal: nominal posture [rad]; action_scale: [rad] per unit action.
        action_offset: ``"nominal"`` or ``"reference"`` (targets around the reference's frame).
        cycle_q: ``(frames, nj)`` the reference's steady cycle [rad].
        control_dt: control period [s].
        actor_terms: ``(name, size)`` of the observation blocks, in order.
        target: the commanded (vx, vy, wz) it was trained for.
        step_period_s, swing_height_m: the reference's gait (for the walking statistics).
        imitated: indices of the imitated joints.
        initial_state: per cycle frame: base height [m], base-frame linear and angular velocity, joint
            velocities (training's reference state initialisation), or None (start at rest).
        library: for a command-box policy, the gait library it was trained on (``library.npz`` beside
            ``policy.json``): the reference cycle then depends on the command; ``cycle_q`` and
            ``initial_state`` are those of ``target``.
        training_physics: the physics it was trained on (policies exported before it was recorded:
            Newton at 4 iterations, 5 ms).
    """

    robot: str
    model_hash: str
    joint_names: tuple[str, ...]
    q_nominal: np.ndarray
    action_scale: float
    action_offset: str
    cycle_q: np.ndarray
    control_dt: float
    actor_terms: tuple[tuple[str, int], ...]
    target: np.ndarray
    step_period_s: float
    swing_height_m: float
    imitated: np.ndarray
    initial_state: dict[str, np.ndarray] | None = None
    library: Any = None
    training_physics: PhysicsConfig = LEGACY_TRAINING_PHYSICS

    def at_command(self, command: np.ndarray) -> PolicyInfo:
        """This info with the reference cycle and initial states of ``command`` (a command-box policy's
        library blend); itself for a single-reference policy."""
        if self.library is None:
            return self
        q, init = _library_cycle(self.library, command)
        return replace(self, cycle_q=q, initial_state=init)

    @property
    def nj(self) -> int:
        return len(self.joint_names)

    @property
    def obs_size(self) -> int:
        return sum(n for _, n in self.actor_terms)


def _array(meta: dict[str, Any], key: str, shape: tuple[int | None, ...], where: str) -> np.ndarray:
    try:
        a = np.asarray(meta[key], dtype=float)
    except KeyError:
        raise PlayerError(f"{where}: no {key!r}") from None
    except (TypeError, ValueError):
        raise PlayerError(f"{where}: {key!r} is not an array of numbers") from None
    if a.ndim != len(shape) or any(s is not None and s != n for s, n in zip(shape, a.shape, strict=True)):
        raise PlayerError(f"{where}: {key!r} has shape {a.shape}, expected {shape}")
    if not np.all(np.isfinite(a)):
        raise PlayerError(f"{where}: {key!r} holds NaN or infinity")
    return a


def read_policy_info(path: str | Path) -> PolicyInfo:
    """Read and check ``policy.json``; a :class:`PlayerError` names the first problem."""
    path = Path(path)
    try:
        meta = json.loads(path.read_text())
    except OSError as e:
        raise PlayerError(f"cannot read {path}: {e.strerror or e}") from e
    except (ValueError, UnicodeDecodeError) as e:
        raise PlayerError(f"{path} is not valid JSON: {e}") from e
    where = str(path)
    if not isinstance(meta, dict):
        raise PlayerError(f"{where}: not a JSON object")
    names = meta.get("joint_names")
    if not isinstance(names, list) or not names or not all(isinstance(n, str) for n in names):
        raise PlayerError(f"{where}: 'joint_names' must be a list of joint names")
    nj = len(names)
    for key in ("robot", "model_hash"):
        if not isinstance(meta.get(key), str):
            raise PlayerError(f"{where}: {key!r} must be a string")
    offset = meta.get("action_offset", "nominal")
    if offset not in ("nominal", "reference"):
        raise PlayerError(f"{where}: unknown action_offset {offset!r}")
    scale = meta.get("action_scale")
    if not is_number(scale) or not 0 < scale < 10:
        raise PlayerError(f"{where}: 'action_scale' must be a number in (0, 10)")
    rate = meta.get("control_rate_hz")
    if not is_number(rate) or not 1 <= rate <= 10_000:
        raise PlayerError(f"{where}: 'control_rate_hz' must be a number in [1, 10000]")
    try:
        terms = tuple((str(n), int(s)) for n, s in meta["observation"]["actor"])
    except (KeyError, TypeError, ValueError):
        raise PlayerError(f"{where}: 'observation.actor' must list [name, size] pairs") from None
    unknown = [n for n, _ in terms if n not in KNOWN_TERMS]
    if unknown:
        raise PlayerError(f"{where}: observation terms {unknown} are unknown to this player "
                          f"(it builds {', '.join(KNOWN_TERMS)})")
    sizes = {"base_ang_vel": 3, "projected_gravity": 3, "command": 3, "joint_pos": nj, "joint_vel": nj,
             "last_action": nj, "phase": 2}
    wrong = [f"{n} ({s}, expected {sizes[n]})" for n, s in terms if s != sizes[n]]
    if wrong:
        raise PlayerError(f"{where}: observation term sizes do not match {nj} joints: {', '.join(wrong)}")
    target = _array(meta, "target", (3,), where)
    lib = init = None
    if "library" in meta:  # a command-box policy: its reference comes from the library beside it
        from gaitref.authoring import library

        lib_path = path.parent / "library.npz"
        try:
            lib = library.load(lib_path)
        except library.LibraryError as e:
            raise PlayerError(f"{where}: a command-box policy needs its gait library beside it: {e}") from None
        want = meta["library"].get("content_hash") if isinstance(meta["library"], dict) else None
        if lib.meta.get("content_hash") != want:
            raise PlayerError(f"{lib_path} is not the library this policy was trained on (content hash differs)")
        if lib.joint_names != tuple(names):
            raise PlayerError(f"{lib_path}: its joints are not the policy's")
        cycle, init = _library_cycle(lib, target)
    else:
        cycle = _array(meta, "reference_cycle_joint_pos", (None, nj), where)
    if len(cycle) < 1:
        raise PlayerError(f"{where}: 'reference_cycle_joint_pos' is empty")
    gait = meta.get("gait", {})
    step_period = gait.get("step_period_s", 0.3) if isinstance(gait, dict) else 0.3
    swing = gait.get("swing_height_m", 0.0) if isinstance(gait, dict) else 0.0
    imitated = np.asarray(meta.get("imitated_joints", list(range(nj))), dtype=int)
    if imitated.ndim != 1 or np.any(imitated < 0) or np.any(imitated >= nj):
        raise PlayerError(f"{where}: 'imitated_joints' must be joint indices")
    if lib is None and isinstance(meta.get("reference_cycle_state"), dict):
        s, f = meta["reference_cycle_state"], len(cycle)
        init = {k: _array(s, k, shape, f"{where} reference_cycle_state") for k, shape in
                (("base_height_m", (f,)), ("base_lin_vel", (f, 3)), ("base_ang_vel", (f, 3)), ("joint_vel", (f, nj)))}
    physics = LEGACY_TRAINING_PHYSICS
    if "training_physics" in meta:
        try:
            physics = PhysicsConfig(**meta["training_physics"])
        except (TypeError, ValueError) as e:
            raise PlayerError(f"{where}: invalid 'training_physics': {e}") from None
    return PolicyInfo(
        robot=meta["robot"], model_hash=meta["model_hash"], joint_names=tuple(names),
        q_nominal=_array(meta, "q_nominal", (nj,), where), action_scale=float(scale), action_offset=offset,
        cycle_q=cycle, control_dt=1.0 / float(rate), actor_terms=terms,
        target=target, step_period_s=float(step_period), swing_height_m=float(swing),
        imitated=imitated, initial_state=init, library=lib, training_physics=physics,
    )


def _library_cycle(lib: Any, command: np.ndarray) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Joint positions ``(F, nj)`` and initial states of a library's cycle at ``command`` (velocities in
    each frame's heading frame, as training's reference state initialisation)."""
    from gaitref.authoring.library import in_heading_frame

    c = lib.at(*lib.reference_commands(np.asarray(command, dtype=float)[None])[0])
    return c.joint_pos, {"base_height_m": c.base_pos[:, 2], "joint_vel": c.joint_vel,
                         "base_lin_vel": in_heading_frame(c.base_yaw, c.base_lin_vel),
                         "base_ang_vel": in_heading_frame(c.base_yaw, c.base_ang_vel)}


def policy_files(path: str | Path) -> tuple[Path, Path]:
    """``(policy.onnx, policy.json)`` of a run folder, a policy folder, or a ``policy.onnx`` path."""
    path = Path(path)
    if path.is_dir():
        onnx_path = path / "policy.onnx"
    elif path.suffix == ".onnx":
        onnx_path = path
    else:
        raise PlayerError(f"{path}: pass a run folder or a .onnx policy (not found or not .onnx)")
    if not onnx_path.is_file():
        raise PlayerError(f"{onnx_path}: no such file (a run exports policy.onnx when its training ends)")
    meta = onnx_path.with_suffix(".json")
    if not meta.is_file():
        raise PlayerError(f"{meta}: no such file (policy.json must sit beside policy.onnx)")
    return onnx_path, meta


@dataclass
class Sensors:
    """One control step's readings, as a robot has them.

    Attributes:
        base_quat_wxyz: base orientation, world frame (an IMU's attitude estimate) [-].
        base_ang_vel: base angular velocity in the base frame (a gyro) [rad/s].
        joint_pos: joint positions [rad], joint_vel: joint velocities [rad/s], in ``joint_names`` order.
    """

    base_quat_wxyz: np.ndarray
    base_ang_vel: np.ndarray
    joint_pos: np.ndarray
    joint_vel: np.ndarray


def projected_gravity(quat_wxyz: np.ndarray) -> np.ndarray:
    """The unit gravity vector (0, 0, -1) expressed in the base frame (as training's observation; an
    IMU's quaternion is normalised first)."""
    q = np.asarray(quat_wxyz, dtype=float)
    return quat_rotate_inverse((q / np.linalg.norm(q))[None], np.array([[0.0, 0.0, -1.0]]))[0]


def check_phase(phase: int, frames: int) -> int:
    """``phase`` as a frame index of a reference cycle of ``frames`` frames; a :class:`PlayerError` naming the
    valid range otherwise (no silent wrap-around: -5 or 999999 is a mistake, not a phase)."""
    if isinstance(phase, bool) or not isinstance(phase, int | np.integer) or not 0 <= phase < frames:
        raise PlayerError(f"--phase must be a frame of the reference cycle, 0 to {frames - 1} (got {phase!r})")
    return int(phase)


class PolicyController:
    """``policy.onnx`` + ``policy.json`` -> joint targets at the control rate, from sensor readings.

    Args:
        onnx_path: the exported network (input ``obs`` (1, d), output ``actions`` (1, nj)).
        info: its ``policy.json`` (:func:`read_policy_info`).
        phase: starting frame of the reference cycle.
    """

    def __init__(self, onnx_path: str | Path, info: PolicyInfo, phase: int = 0, *, threads: int = 1) -> None:
        try:
            import onnxruntime as ort
        except ImportError as e:
            raise PlayerError("gaitref play needs onnxruntime: pip install 'gaitref[play]'") from e
        opts = ort.SessionOptions()
        opts.intra_op_num_threads = threads
        opts.inter_op_num_threads = 1
        try:
            self._session = ort.InferenceSession(str(onnx_path), sess_options=opts, providers=["CPUExecutionProvider"])
        except Exception as e:  # noqa: BLE001 - onnxruntime raises its own exception types for bad files
            raise PlayerError(f"{onnx_path}: not a loadable ONNX policy ({str(e).splitlines()[0][:200]})") from e
        inputs, outputs = self._session.get_inputs(), self._session.get_outputs()
        if len(inputs) != 1 or inputs[0].shape[-1] != info.obs_size:
            got = [tuple(i.shape) for i in inputs]
            raise PlayerError(f"{onnx_path}: expects inputs {got}; policy.json describes one of {info.obs_size}")
        self._input, self._output = inputs[0].name, outputs[0].name
        self.info = info
        self.reset(phase)

    def reset(self, phase: int = 0) -> None:
        """Start over at ``phase`` (a frame of the reference cycle), with a zero-residual last action."""
        self._cycle, self._command = self.info.cycle_q, tuple(self.info.target)
        self.frame = check_phase(phase, len(self.info.cycle_q))
        # as training's resets: the action that would have held the reference's posture
        self.last_action = (self.info.cycle_q[self.frame] - self.offset()) / self.info.action_scale

    def offset(self) -> np.ndarray:
        """Joint targets of a zero action at the current frame [rad]."""
        info = self.info
        return self._cycle[self.frame] if info.action_offset == "reference" else info.q_nominal

    def reference_q(self) -> np.ndarray:
        """The reference's joint positions at the current frame (of the current command's cycle) [rad]."""
        return self._cycle[self.frame]

    def _follow(self, command: np.ndarray) -> None:
        """A command-box policy's reference cycle is its library's blend at the command."""
        key = tuple(float(c) for c in command)
        if self.info.library is not None and key != self._command:
            lib = self.info.library
            self._cycle, self._command = lib.at(*lib.reference_commands(np.array([key]))[0]).joint_pos, key

    def observation(self, sensors: Sensors, command: np.ndarray) -> np.ndarray:
        """The actor's observation ``(1, d)`` float32, in ``policy.json``'s order."""
        info = self.info
        angle = 2 * math.pi * self.frame / len(info.cycle_q)
        blocks = {
            "base_ang_vel": sensors.base_ang_vel, "projected_gravity": projected_gravity(sensors.base_quat_wxyz),
            "command": command, "joint_pos": np.asarray(sensors.joint_pos) - info.q_nominal,
            "joint_vel": sensors.joint_vel, "last_action": self.last_action,
            "phase": np.array([math.sin(angle), math.cos(angle)]),
        }
        return np.concatenate([np.asarray(blocks[n], dtype=float).ravel() for n, _ in info.actor_terms])[None].astype(
            np.float32)

    def actions(self, obs: np.ndarray) -> np.ndarray:
        """The network's raw actions ``(nj,)`` for one observation."""
        return self._session.run([self._output], {self._input: obs})[0][0].astype(float)

    def step(self, sensors: Sensors, command: np.ndarray) -> np.ndarray:
        """Joint targets [rad] for this control period; advances the phase by one frame."""
        self._follow(np.asarray(command, dtype=float))
        a = self.actions(self.observation(sensors, np.asarray(command, dtype=float)))
        if not np.all(np.isfinite(a)):
            raise PlayerError("the policy output NaN or infinity")
        a = np.clip(a, -100.0, 100.0)
        targets = self.offset() + self.info.action_scale * a
        self.last_action = a
        self.frame = (self.frame + 1) % len(self.info.cycle_q)
        return targets


# -- command schedules -------------------------------------------------------------------------
@dataclass(frozen=True)
class Segment:
    """Hold ``command`` (vx [m/s], vy [m/s], wz [rad/s]) for ``seconds``."""

    seconds: float
    command: tuple[float, float, float]


def make_segment(seconds: Any, command: Any, where: str) -> Segment:
    """A checked :class:`Segment` (``where`` names the source in errors)."""
    if not is_number(seconds) or not 0 < seconds <= MAX_PLAY_S:
        raise PlayerError(f"{where}: seconds must be a number in (0, {MAX_PLAY_S:g}] (got {seconds!r})")
    if (not isinstance(command, list | tuple) or len(command) != 3
            or not all(is_number(c) and abs(c) <= 10 for c in command)):
        raise PlayerError(f"{where}: command must be three numbers vx, vy, wz with |value| <= 10 (got {command!r})")
    return Segment(float(seconds), tuple(float(c) for c in command))


def parse_command(text: str) -> tuple[float, float, float]:
    """``"vx,vy,wz"`` -> a command; a :class:`PlayerError` otherwise."""
    try:
        parts = [float(p) for p in text.split(",")]
    except ValueError:
        raise PlayerError(f"--command must be three numbers vx,vy,wz (got {text!r})") from None
    return make_segment(1.0, parts, "--command").command


def read_schedule(path: str | Path) -> list[Segment]:
    """A TOML schedule: ``[[segment]]`` tables with ``seconds`` and ``command = [vx, vy, wz]``."""
    path = Path(path)
    doc = read_toml(path, PlayerError, "schedule")
    unknown = set(doc) - {"segment"}
    segs = doc.get("segment")
    if unknown or not isinstance(segs, list) or not segs or len(segs) > MAX_SEGMENTS:
        raise PlayerError(f"{path}: a schedule is 1 to {MAX_SEGMENTS} [[segment]] tables (seconds, command)"
                          + (f"; unknown keys {sorted(unknown)}" if unknown else ""))
    out = []
    for i, s in enumerate(segs):
        where = f"{path} segment {i + 1}"
        if not isinstance(s, dict) or set(s) - {"seconds", "command"}:
            raise PlayerError(f"{where}: only seconds and command are allowed")
        out.append(make_segment(s.get("seconds"), s.get("command"), where))
    if sum(s.seconds for s in out) > MAX_PLAY_S:
        raise PlayerError(f"{path}: the schedule is longer than {MAX_PLAY_S:g} s")
    return out


# -- the sim-to-sim player ---------------------------------------------------------------------
@dataclass
class SegmentReport:
    """Tracking over one schedule segment (means over the steps the robot was up)."""

    start_s: float
    seconds: float
    command: list[float]
    achieved: list[float]
    abs_error: list[float]

    def to_dict(self) -> dict[str, Any]:
        return {k: getattr(self, k) for k in ("start_s", "seconds", "command", "achieved", "abs_error")}


@dataclass
class PlayReport:
    """Result of :func:`play`: the walking statistics on the trained target, per-segment tracking,
    when the robot fell (None: it did not) and the physics it ran with."""

    walk: WalkReport
    segments: list[SegmentReport]
    fell_at_s: float | None
    physics: dict[str, float | str]

    def to_dict(self) -> dict[str, Any]:
        return {"walk": self.walk.to_dict(), "segments": [s.to_dict() for s in self.segments],
                "fell_at_s": self.fell_at_s, "physics": self.physics}


def start_state(model: Any, data: Any, index: Any, info: PolicyInfo, frame: int = 0, start: str = "reference") -> None:
    """Put a MuJoCo robot in the reference's posture at cycle ``frame``, feet on the floor: with the
    reference's velocities (``"reference"``, as training's episodes start) or at rest (``"rest"``, and for
    a policy.json without initial states)."""
    from gaitref.simulation.scene import place_on_floor, set_state

    init = info.initial_state if start == "reference" else None
    up = np.array([0, 0, 0, 1.0])
    if init is None:
        set_state(model, data, index, np.array([0.0, 0.0, 1.0]), up, info.cycle_q[frame])
    else:
        set_state(model, data, index, np.array([0.0, 0.0, init["base_height_m"][frame]]), up, info.cycle_q[frame],
                  init["base_lin_vel"][frame], init["base_ang_vel"][frame], init["joint_vel"][frame])
    place_on_floor(model, data, index)


def play(robot: Any, onnx_path: str | Path, info: PolicyInfo, schedule: list[Segment], *,
         physics: PhysicsConfig = SIM_TO_SIM_PHYSICS, start: str = "reference", phase: int = 0,
         frame_callback: Callable[[Any, Any, int], None] | None = None) -> PlayReport:
    """Run the policy in one MuJoCo robot following ``schedule``; see the module docstring.

    Args:
        robot: the :class:`gaitref.robot.Robot` the policy was trained on (its hash is checked).
        start: ``"reference"`` (the reference's state at ``phase``, as training's episodes start) or
            ``"rest"`` (standing still in the reference's posture at ``phase``).
        frame_callback: ``(model, data, k)`` after every control step (video, viewer).
    """
    import mujoco

    from gaitref.simulation.scene import SceneIndex, build_model

    if robot.model_hash != info.model_hash:
        raise PlayerError(f"the policy was trained on another model of {info.robot!r} (model hash differs): "
                          "retrain it, or pass the robot spec it was trained with")
    if tuple(robot.joint_names) != info.joint_names:
        raise PlayerError("the policy's joint names do not match the robot's")
    if abs(physics.control_dt - info.control_dt) > 1e-9:
        raise PlayerError(f"control period {physics.control_dt} s differs from the policy's {info.control_dt} s")
    if start not in ("reference", "rest"):
        raise PlayerError(f"start must be 'reference' or 'rest' (got {start!r})")
    m = build_model(robot, physics)
    d = mujoco.MjData(m)
    idx = SceneIndex(m, robot)
    info = info.at_command(np.array(schedule[0].command)) if schedule else info  # start in the first command's cycle
    ctrl = PolicyController(onnx_path, info, phase)
    start_state(m, d, idx, info, ctrl.frame, start)
    substeps = physics.substeps
    steps = [round(s.seconds / physics.control_dt) for s in schedule]
    if not schedule or min(steps) < 1:
        raise PlayerError(f"every segment must last at least one control period ({physics.control_dt} s)")
    total = sum(steps)
    commands = np.repeat(np.array([s.command for s in schedule]), steps, axis=0)
    rec = Samples.empty(total, 1)
    limit = m.actuator_forcerange[idx.actuator, 1]
    fell_at = None
    up = np.ones(1, dtype=bool)
    for k in range(total):
        quat = d.qpos[3:7].copy()
        sensors = Sensors(base_quat_wxyz=quat, base_ang_vel=d.qvel[3:6].copy(), joint_pos=d.qpos[idx.qpos].copy(),
                          joint_vel=d.qvel[idx.dof].copy())
        d.ctrl[idx.actuator] = ctrl.step(sensors, commands[k])
        mujoco.mj_step(m, d, nstep=substeps)
        mujoco.mj_forward(m, d)  # sensors and sites of the new state
        if not np.all(np.isfinite(d.qpos)) or d.qpos[2] < robot.spec.fall_height:
            up[0] = False
            if fell_at is None:
                fell_at = (k + 1) * physics.control_dt
        v_base = quat_rotate_inverse(d.qpos[None, 3:7], d.qvel[None, :3])
        q = d.qpos[idx.qpos][None]
        rec.record(k, up=up.copy(), v_base=v_base, w_base=d.qvel[3:6][None],
                   contact=idx.foot_forces(d.sensordata[None]) > idx.contact_force_threshold,
                   foot_z=d.site_xpos[idx.sole_site, 2][None],
                   q=q[:, info.imitated], q_ref=ctrl.reference_q()[None, info.imitated],
                   torque=d.actuator_force[idx.actuator][None], torque_limit=limit, qd=d.qvel[idx.dof][None],
                   v_max=robot.v_max)
        if frame_callback is not None:
            frame_callback(m, d, k)
        if fell_at is not None and k * physics.control_dt > fell_at + 0.5:
            rec = _truncate(rec, k + 1)
            break
    walk = summarize(rec, dt=physics.control_dt, target=info.target, step_period_s=info.step_period_s,
                     swing_height_m=info.swing_height_m, mass_kg=float(m.body_mass.sum()))
    segs, t0 = [], 0
    vel = rec.velocity[:, 0]
    for seg, n in zip(schedule, steps, strict=True):
        sl = slice(t0, min(t0 + n, len(vel)))
        okk = rec.valid[sl, 0]
        ach = vel[sl][okk].mean(axis=0) if okk.any() else np.full(3, np.nan)
        segs.append(SegmentReport(start_s=t0 * physics.control_dt, seconds=seg.seconds, command=list(seg.command),
                                  achieved=ach.tolist(), abs_error=np.abs(ach - np.array(seg.command)).tolist()))
        t0 += n
        if t0 >= len(vel):
            break
    return PlayReport(walk=walk, segments=segs, fell_at_s=fell_at, physics=asdict(physics))


def _truncate(rec: Samples, n: int) -> Samples:
    return Samples(**{k: getattr(rec, k)[:n] for k in rec.__dataclass_fields__})
