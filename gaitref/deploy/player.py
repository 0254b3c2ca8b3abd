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

from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from gaitref.criterion import Samples, WalkReport, summarize
from gaitref.deploy.controller import PolicyController, Sensors
from gaitref.deploy.policy_file import PolicyInfo
from gaitref.deploy.schedule import Segment
from gaitref.errors import PlayerError
from gaitref.rotations import quat_rotate_inverse
from gaitref.simulation.scene import PhysicsConfig

#: The sim-to-sim setting: PD at 400 Hz and a converged constraint solver (training: 200 Hz, 4 iterations).
SIM_TO_SIM_PHYSICS = PhysicsConfig(timestep=0.0025, control_dt=0.02, solver_iterations=50, ls_iterations=50)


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
    """Result of :func:`play`: the walking statistics (judged against :func:`judged_command`), per-segment tracking,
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
    reference's velocities (``"reference"``, as training's episodes start: under a steered clock scaled by its
    start rate) or at rest (``"rest"``, and for a policy.json without initial states)."""
    from gaitref.simulation.scene import place_on_floor, set_state

    init = info.initial_state if start == "reference" else None
    up = np.array([0, 0, 0, 1.0])
    if init is None:
        set_state(model, data, index, np.array([0.0, 0.0, 1.0]), up, info.cycle_q[frame])
    else:
        k = info.clock_start_rate if info.clock_kind == "steered" else 1.0  # the reference played at that rate
        set_state(model, data, index, np.array([0.0, 0.0, init["base_height_m"][frame]]), up, info.cycle_q[frame],
                  k * init["base_lin_vel"][frame], k * init["base_ang_vel"][frame], k * init["joint_vel"][frame])
    place_on_floor(model, data, index)


class PolicySim:
    """One MuJoCo robot driven by an ONNX policy, one control period at a time (``play`` and the studio).

    Args:
        robot: the :class:`gaitref.robot.Robot` the policy was trained on (its hash is checked).
        command: the first command (vx [m/s], vy [m/s], wz [rad/s]): a command-box policy starts in its cycle.
        start: ``"reference"`` (the reference's state at ``phase``, as training's episodes start) or
            ``"rest"`` (standing still in the reference's posture at ``phase``).
    """

    def __init__(self, robot: Any, onnx_path: str | Path, info: PolicyInfo, command: Any, *,
                 physics: PhysicsConfig = SIM_TO_SIM_PHYSICS, start: str = "reference", phase: int = 0) -> None:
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
        self._mujoco = mujoco
        self.robot, self.physics = robot, physics
        self.model = build_model(robot, physics)
        self.data = mujoco.MjData(self.model)
        self.index = SceneIndex(self.model, robot)
        self.info = info.at_command(np.asarray(command, dtype=float))  # start in the first command's cycle
        self.controller = PolicyController(onnx_path, self.info, phase)
        start_state(self.model, self.data, self.index, self.info, int(self.controller.frame), start)

    @property
    def fallen(self) -> bool:
        """The base below the robot's fall height, or the state no longer finite."""
        d = self.data
        return bool(not np.all(np.isfinite(d.qpos)) or d.qpos[2] < self.robot.spec.fall_height)

    def base_velocity(self) -> np.ndarray:
        """The base's linear velocity in its own frame [m/s] (``(1, 3)``)."""
        return quat_rotate_inverse(self.data.qpos[None, 3:7], self.data.qvel[None, :3])

    def step(self, command: Any) -> None:
        """One control period: read the sensors, run the policy for ``command``, simulate its substeps."""
        d, idx = self.data, self.index
        sensors = Sensors(base_quat_wxyz=d.qpos[3:7].copy(), base_ang_vel=d.qvel[3:6].copy(),
                          joint_pos=d.qpos[idx.qpos].copy(), joint_vel=d.qvel[idx.dof].copy())
        d.ctrl[idx.actuator] = self.controller.step(sensors, np.asarray(command, dtype=float))
        self._mujoco.mj_step(self.model, d, nstep=self.physics.substeps)
        self._mujoco.mj_forward(self.model, d)  # sensors and sites of the new state


def judged_command(info: PolicyInfo, schedule: list[Segment]) -> tuple[float, float, float]:
    """The command (vx [m/s], vy [m/s], wz [rad/s]) that :func:`play`'s walking statistics are judged against: a
    schedule of one segment (``play --command``) against its own command, a longer schedule against the policy's
    trained target."""
    if len(schedule) == 1:
        return tuple(float(v) for v in schedule[0].command)  # type: ignore[return-value]
    return tuple(float(v) for v in info.target)  # type: ignore[return-value]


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
    steps = [round(s.seconds / physics.control_dt) for s in schedule]
    if not schedule or min(steps) < 1:
        raise PlayerError(f"every segment must last at least one control period ({physics.control_dt} s)")
    sim = PolicySim(robot, onnx_path, info, schedule[0].command, physics=physics, start=start, phase=phase)
    m, d, idx, info = sim.model, sim.data, sim.index, sim.info
    total = sum(steps)
    commands = np.repeat(np.array([s.command for s in schedule]), steps, axis=0)
    rec = Samples.empty(total, 1)
    limit = m.actuator_forcerange[idx.actuator, 1]
    fell_at = None
    up = np.ones(1, dtype=bool)
    for k in range(total):
        sim.step(commands[k])
        if sim.fallen:
            up[0] = False
            if fell_at is None:
                fell_at = (k + 1) * physics.control_dt
        q = d.qpos[idx.qpos][None]
        rec.record(k, up=up.copy(), v_base=sim.base_velocity(), w_base=d.qvel[3:6][None],
                   contact=idx.foot_forces(d.sensordata[None]) > idx.contact_force_threshold,
                   foot_z=d.site_xpos[idx.sole_site, 2][None],
                   q=q[:, info.imitated], q_ref=sim.controller.reference_q()[None, info.imitated],
                   torque=d.actuator_force[idx.actuator][None], torque_limit=limit, qd=d.qvel[idx.dof][None],
                   v_max=robot.v_max, foot_xy=d.site_xpos[idx.sole_site, :2][None],
                   base_quat_wxyz=d.qpos[None, 3:7])
        if frame_callback is not None:
            frame_callback(m, d, k)
        if fell_at is not None and k * physics.control_dt > fell_at + 0.5:
            rec = rec.until(k + 1)
            break
    walk = summarize(rec, dt=physics.control_dt, target=judged_command(info, schedule),
                     step_period_s=info.step_period_s, swing_height_m=info.swing_height_m,
                     double_support=info.double_support, mass_kg=float(m.body_mass.sum()))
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
