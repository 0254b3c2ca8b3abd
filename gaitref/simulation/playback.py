"""Open-loop physics playback of a reference: does it stand on its own?

The reference's joint positions are sent as position targets at the control rate (50 Hz),
PD runs at the physics rate (200 Hz), nothing else acts. The robot starts in the reference's
first frame (base pose, joints and their velocities) with its feet resting on the floor.
A control run holds the reference's first posture for the same time: if the robot cannot
stand still, the model or its gains are at fault, not the reference.

Everything is sampled at the control rate. A fall is the base dropping below the robot's
fall height; a step is a physics touch-down of a foot that was off the floor for at least
two samples (40 ms).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

import mujoco
import numpy as np

from gaitref.authoring.keyframes import body_pose
from gaitref.authoring.reference import Reference
from gaitref.criterion import SATURATION
from gaitref.errors import ReferenceFileError, SimulationError
from gaitref.robot import Robot
from gaitref.rotations import quat_wxyz_to_rpy
from gaitref.simulation.contacts import touchdowns_and_clearance
from gaitref.simulation.scene import (
    PhysicsConfig,
    SceneIndex,
    build_model,
    legs_overlap_m,
    place_on_floor,
    set_state,
)
from gaitref.simulation.timing import compared_frame, target_frame
from gaitref.validate import number_problem

#: Longest check [s]: ten minutes of simulated walking is far more than a reference needs to fall.
MAX_CHECK_S = 600.0


@dataclass
class Trace:
    """Samples of one playback at the control rate; ``(m, ...)`` arrays.

    Attributes:
        time: [s], at the end of each control step. base_pos: world [m]. base_rpy: roll, pitch,
        yaw [rad]. q: joint positions [rad]; qd: joint velocities [rad/s]. q_target: the target
        held during the step; q_ref: the reference frame the state is compared with
        (:func:`gaitref.simulation.timing.compared_frame`) [rad]. torque: actuator (PD) forces [N m].
        saturated: the PD at its clip, i.e. the joint on its torque-speed envelope. contact: feet
        on the floor. foot_pos: sole sites, world [m]. fall_index: first fallen sample or None.
    """

    time: np.ndarray
    base_pos: np.ndarray
    base_rpy: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    q_target: np.ndarray
    q_ref: np.ndarray
    torque: np.ndarray
    saturated: np.ndarray
    contact: np.ndarray
    foot_pos: np.ndarray
    fall_index: int | None
    sim_wall_s: float = 0.0


def trace_qpos(model: Any, index: Any, trace: Trace) -> np.ndarray:
    """MuJoCo ``qpos`` ``(m, nq)`` of each sample of ``trace`` (base pose and joints; to replay it)."""
    from gaitref.rotations import rpy_to_quat_wxyz

    qpos = np.tile(model.qpos0, (len(trace.time), 1))
    qpos[:, :3] = trace.base_pos
    qpos[:, 3:7] = rpy_to_quat_wxyz(trace.base_rpy)
    qpos[:, index.qpos] = trace.q
    return qpos


def joint_targets(ref: Reference, n: int) -> np.ndarray:
    """``(n, nj)`` targets: the reference, then its steady cycle repeated by phase if ``n`` exceeds it."""
    q = ref.joint_pos
    if n <= len(q):
        return q[:n]
    start, stop = ref.meta["steady_cycle"]
    cycle = q[start:stop]
    extra = n - len(q)
    # frames after the end continue the phase: frame len(q) has phase (len(q) % fpc)
    fpc = stop - start
    offset = len(q) % fpc
    idx = (offset + np.arange(extra)) % fpc
    return np.vstack([q, cycle[idx]])


def play(robot: Robot, ref: Reference, duration: float, *, hold_first: bool = False,
         physics: PhysicsConfig | None = None, frame_callback: Any = None,
         model: mujoco.MjModel | None = None) -> Trace:
    """Simulate ``duration`` seconds open loop; ``hold_first`` holds the first posture instead.

    ``frame_callback(model, data, k)`` is called after every control step (for video).
    Simulation continues 0.5 s past a fall, then stops.
    """
    import time as _time

    physics = physics or PhysicsConfig()
    if abs(physics.control_dt - ref.dt) > 1e-9:
        raise ReferenceFileError(f"reference dt {ref.dt} s differs from the control period {physics.control_dt} s")
    if tuple(ref.joint_names) != robot.joint_names:
        raise ReferenceFileError("reference joint names do not match the robot")
    m = model if model is not None else build_model(robot, physics)
    d = mujoco.MjData(m)
    idx = SceneIndex(m, robot)
    n = int(round(duration / physics.control_dt))
    frames = np.tile(ref.joint_pos[0], (n + 1, 1)) if hold_first else joint_targets(ref, n + 1)
    steps = np.arange(n)
    targets, q_ref = frames[target_frame(steps)], frames[compared_frame(steps)]
    qd0 = np.zeros(robot.nj) if hold_first else ref.joint_vel[0]
    v0 = np.zeros(3) if hold_first else ref.base_lin_vel[0]
    w0 = np.zeros(3) if hold_first else ref.base_ang_vel[0]
    set_state(m, d, idx, ref.base_pos[0], ref.base_quat_xyzw[0], ref.joint_pos[0], v0, w0, qd0)
    place_on_floor(m, d, idx)
    feet = idx.foot_geoms
    foot_of = np.full(m.ngeom, -1)
    foot_of[feet[0]] = 0
    foot_of[feet[1]] = 1
    foot_of[idx.floor_geom] = -2
    limit = m.actuator_forcerange[idx.actuator, 1]
    base_pos = np.empty((n, 3))
    quat = np.empty((n, 4))
    q = np.empty((n, robot.nj))
    qd = np.empty((n, robot.nj))
    torque = np.empty((n, robot.nj))
    contact = np.zeros((n, 2), dtype=bool)
    foot_pos = np.empty((n, 2, 3))
    fall_index = None
    stop_at = n
    fall_h = robot.spec.fall_height
    act, qadr, dadr, sole = idx.actuator, idx.qpos, idx.dof, idx.sole_site
    callback_s = 0.0
    t0 = _time.perf_counter()
    k = -1
    for k in range(n):
        d.ctrl[act] = targets[k]
        mujoco.mj_step(m, d, nstep=physics.substeps)
        if d.ncon:
            pairs = foot_of[d.contact.geom[: d.ncon]]  # (ncon, 2): -2 floor, 0/1 feet, -1 other
            with_floor = pairs[(pairs == -2).any(axis=1)].max(axis=1)
            contact[k, 0], contact[k, 1] = (with_floor == 0).any(), (with_floor == 1).any()
        base_pos[k] = d.qpos[:3]
        quat[k] = d.qpos[3:7]
        q[k] = d.qpos[qadr]
        qd[k] = d.qvel[dadr]
        torque[k] = d.actuator_force[act]
        foot_pos[k] = d.site_xpos[sole]
        if frame_callback is not None:
            tc = _time.perf_counter()
            frame_callback(m, d, k)
            callback_s += _time.perf_counter() - tc
        if fall_index is None and d.qpos[2] < fall_h:
            fall_index = k
            stop_at = min(n, k + int(round(0.5 / physics.control_dt)))
        if k + 1 >= stop_at:
            break
    if d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number or not np.all(np.isfinite(d.qpos)):
        raise SimulationError(f"physics became unstable (bad accelerations) by t = {d.time:.3f} s")
    wall = _time.perf_counter() - t0 - callback_s  # simulation alone, rendering excluded
    m_ = k + 1
    time = (np.arange(m_) + 1) * physics.control_dt
    return Trace(
        time=time, base_pos=base_pos[:m_], base_rpy=np.array([quat_wxyz_to_rpy(x) for x in quat[:m_]]),
        q=q[:m_], qd=qd[:m_], q_target=targets[:m_], q_ref=q_ref[:m_], torque=torque[:m_],
        saturated=np.abs(torque[:m_]) >= SATURATION * limit, contact=contact[:m_],
        foot_pos=foot_pos[:m_], fall_index=fall_index, sim_wall_s=wall,
    )


def count_touchdowns(contact: np.ndarray, upto: int | None = None) -> int:
    """Touch-downs in a ``(m, 2)`` contact trace: contact after >= 2 samples in the air."""
    c = contact if upto is None else contact[: upto + 1]
    counts, _ = touchdowns_and_clearance(c[:, None, :], np.zeros((len(c), 1, c.shape[1])))
    return int(counts[0])


@dataclass
class RunReport:
    """Figures of one playback (see :func:`analyse`)."""

    verdict: str
    fell: bool
    fall_time: float | None
    simulated_s: float
    steps: int
    distance_m: float
    intended_distance_m: float
    heading_drift_rad: float
    tracking_error_peak_rad: float
    tracking_error_mean_rad: float
    saturation_fraction: float
    saturated_joints: dict[str, float]
    peak_joint_speed_rad_s: float
    peak_joint_speed_ratio: float
    peak_joint_speed_joint: str
    foot_slip_m: float
    roll_at_end_rad: float
    pitch_at_end_rad: float
    base_height_at_end_m: float
    sim_wall_s: float


@dataclass
class CheckReport:
    """The open-loop check of a reference and its stand-still control run."""

    robot: str
    reference: dict[str, Any]
    duration_s: float
    reference_run: RunReport
    control_run: RunReport
    notes: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def reference_base_pose(ref: Reference, t: float) -> np.ndarray:
    """The reference's planar base pose (x, y, yaw) at time ``t`` [s]; past its end, the command continues it."""
    yaw = ref.base_yaw
    last = ref.time[-1]
    if t <= last:
        return np.array([np.interp(t, ref.time, ref.base_pos[:, 0]), np.interp(t, ref.time, ref.base_pos[:, 1]),
                         np.interp(t, ref.time, yaw)])
    pose, _, _ = body_pose(ref.gait, np.array([last, t]))
    c, s = np.cos(yaw[-1] - pose[0, 2]), np.sin(yaw[-1] - pose[0, 2])
    dx, dy = pose[1, :2] - pose[0, :2]
    return np.array([ref.base_pos[-1, 0] + c * dx - s * dy, ref.base_pos[-1, 1] + s * dx + c * dy,
                     yaw[-1] + pose[1, 2] - pose[0, 2]])


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def analyse(robot: Robot, ref: Reference, tr: Trace, *, hold_first: bool) -> RunReport:
    """Verdict and figures of a trace, measured up to the fall (or the end)."""
    end = tr.fall_index if tr.fall_index is not None else len(tr.time) - 1
    sl = slice(0, end + 1)
    imitated = ref.imitated_index
    err = np.abs(tr.q[sl][:, imitated] - tr.q_ref[sl][:, imitated])
    speed = np.abs(tr.qd[sl]).max(axis=0)
    j_fast = int(np.argmax(speed / robot.v_max))
    sat = tr.saturated[sl]
    per_joint = sat.mean(axis=0)
    sat_joints = {robot.joint_names[j]: round(float(per_joint[j]), 4)
                  for j in np.argsort(-per_joint) if per_joint[j] >= 0.01}
    moved = tr.base_pos[end, :2] - tr.base_pos[0, :2]
    t_end = float(tr.time[end])
    if hold_first:
        intended, yaw_ref = 0.0, 0.0
    else:
        xy_yaw = reference_base_pose(ref, t_end)
        intended = float(np.linalg.norm(xy_yaw[:2] - ref.base_pos[0, :2]))
        yaw_ref = float(xy_yaw[2])
    slip = 0.0
    for foot in range(2):
        both = tr.contact[1 : end + 1, foot] & tr.contact[:end, foot]
        dxy = np.linalg.norm(np.diff(tr.foot_pos[: end + 1, foot, :2], axis=0), axis=1)
        slip += float(dxy[both].sum())
    steps = count_touchdowns(tr.contact, end)
    fell = tr.fall_index is not None
    h = float(tr.base_pos[end, 2])
    if fell:
        verdict = (f"FALLS after {steps} step{'s' if steps != 1 else ''} (t = {t_end:.2f} s): "
                   f"base height {h:.3f} m < {robot.spec.fall_height:.3f} m")
    else:
        verdict = f"STANDS for {t_end:.1f} s"
    return RunReport(
        verdict=verdict, fell=fell, fall_time=t_end if fell else None, simulated_s=float(tr.time[-1]),
        steps=steps, distance_m=float(np.linalg.norm(moved)), intended_distance_m=intended,
        heading_drift_rad=_wrap(float(tr.base_rpy[end, 2]) - yaw_ref),
        tracking_error_peak_rad=float(err.max()), tracking_error_mean_rad=float(err.mean()),
        saturation_fraction=float(sat.any(axis=1).mean()), saturated_joints=sat_joints,
        peak_joint_speed_rad_s=float(speed[j_fast]), peak_joint_speed_ratio=float(speed[j_fast] / robot.v_max[j_fast]),
        peak_joint_speed_joint=robot.joint_names[j_fast],
        foot_slip_m=slip, roll_at_end_rad=float(tr.base_rpy[end, 0]), pitch_at_end_rad=float(tr.base_rpy[end, 1]),
        base_height_at_end_m=h, sim_wall_s=tr.sim_wall_s,
    )


def check_duration(duration: float) -> float:
    """``duration`` [s] if it is a finite number in (0, MAX_CHECK_S]; else a SimulationError saying why."""
    problem = number_problem("duration", duration, 0.0, MAX_CHECK_S, lo_open=True,
                             why="s; a check simulates at most ten minutes")
    if problem:
        raise SimulationError(problem)
    return float(duration)


#: Foot slip while holding still that ``check`` warns about [m].
SLIP_WARNING_M = 0.02
#: How deep the reference's legs may pass through each other before ``check`` says so [m].
LEGS_OVERLAP_NOTE_M = 0.001


def check(robot: Robot, ref: Reference, duration: float | None = None, *,
          physics: PhysicsConfig | None = None, frame_callback: Any = None) -> tuple[CheckReport, Trace, Trace]:
    """Play ``ref`` open loop and hold its first posture, both for ``duration`` [s] (default: the reference's)."""
    duration = check_duration(duration if duration is not None else ref.duration)
    physics = physics or PhysicsConfig()
    model = build_model(robot, physics)
    tr = play(robot, ref, duration, physics=physics, frame_callback=frame_callback, model=model)
    ctrl = play(robot, ref, duration, hold_first=True, physics=physics, model=model)
    run, control = analyse(robot, ref, tr, hold_first=False), analyse(robot, ref, ctrl, hold_first=True)
    from gaitref.simulation.urdf_import import model_notes

    notes = [f"model: {n}" for n in model_notes(robot)]
    if control.fell:
        notes.append("the robot cannot stand still in the reference's first posture: the model or its PD gains "
                     "are wrong, not the reference")
    elif control.foot_slip_m > SLIP_WARNING_M:
        notes.append(f"the feet slid {control.foot_slip_m * 1000:.0f} mm while standing still: the robot is not "
                     "resting on its feet (floor contact, placement or gains)")
    overlap = legs_overlap_m(model, SceneIndex(model, robot), ref.base_pos, ref.base_yaw, ref.joint_pos)
    if overlap.max() > LEGS_OVERLAP_NOTE_M:
        notes.append(f"the reference's legs pass through each other in {int((overlap > LEGS_OVERLAP_NOTE_M).sum())} "
                     f"of {len(overlap)} frames (up to {overlap.max() * 1000:.0f} mm): the robot cannot take those "
                     "postures (a wider --foot-spacing keeps the legs apart)")
    ik = ref.meta.get("ik", {})
    if ik.get("speed_ratio_max", 0.0) > 1.0:
        notes.append(f"the reference asks {ik.get('speed_ratio_joint')} for {ik['speed_ratio_max'] * 100:.0f} % of "
                     f"its no-load speed (in the physics: {run.peak_joint_speed_ratio * 100:.0f} % at the most): the "
                     "servos cannot follow it there")
    g = ref.meta["gait"]
    report = CheckReport(
        robot=robot.name,
        reference={"vx": g["vx"], "vy": g["vy"], "wz": g["wz"], "duration_s": ref.duration,
                   "content_hash": ref.meta["content_hash"]},
        duration_s=duration, reference_run=run, control_run=control, notes=notes,
    )
    return report, tr, ctrl
