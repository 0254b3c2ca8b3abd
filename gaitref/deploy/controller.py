"""The part of a policy a robot's own control loop runs (``examples/deploy_loop.py``): sensor readings in,
joint targets out, at the control rate, with ONNX Runtime and without torch."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gaitref.deploy.policy_file import PolicyInfo, actor_observation, zero_action_targets
from gaitref.errors import PlayerError
from gaitref.simulation.timing import at_phase, next_clock_rate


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


def check_phase(phase: int, frames: int) -> int:
    """``phase`` as a frame index of a reference cycle of ``frames`` frames; a :class:`PlayerError` naming the
    valid range otherwise (no silent wrap-around: -5 or 999999 is a mistake, not a phase)."""
    if isinstance(phase, bool) or not isinstance(phase, int | np.integer) or not 0 <= phase < frames:
        raise PlayerError(f"--phase must be a frame of the reference cycle, 0 to {frames - 1} (got {phase!r})")
    return int(phase)


class PolicyController:
    """``policy.onnx`` + ``policy.json`` -> joint targets at the control rate, from sensor readings.

    Args:
        onnx_path: the exported network (input ``obs`` (1, d), output ``actions`` (1, nj), or (1, nj + 1) under the
            learned clock: the last is the phase rate's action).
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
        width = outputs[0].shape[-1] if outputs else None
        if isinstance(width, int) and width != info.num_actions:
            raise PlayerError(f"{onnx_path}: outputs {width} actions; policy.json describes {info.num_actions}")
        self._input, self._output = inputs[0].name, outputs[0].name
        self.info = info
        self.reset(phase)

    def reset(self, phase: int = 0) -> None:
        """Start over at ``phase`` (a frame of the reference cycle), with a zero-residual last action."""
        self._cycle, self._command = self.info.cycle_q, tuple(self.info.target)
        self.frame: int | float = check_phase(phase, len(self.info.cycle_q))
        if self.info.clock_rate_range is not None:
            self.frame = float(self.frame)  # the learned clock's phase is fractional
        self.clock_rate = self.info.clock_start_rate  # where training's evaluations started the steered clock
        # as training's resets: the action that would have held the reference's posture
        self.last_action = (self.info.cycle_q[int(self.frame)] - self.offset()) / self.info.action_scale

    def offset(self) -> np.ndarray:
        """Joint targets of a zero action at the current frame [rad]."""
        info = self.info
        return zero_action_targets(info.action_offset, info.q_nominal, self.reference_q(), info.anchor_share)

    def reference_q(self) -> np.ndarray:
        """The reference's joint positions at the current phase (of the current command's cycle) [rad]."""
        return at_phase(self._cycle, np.asarray([self.frame]))[0]

    def _follow(self, command: np.ndarray) -> None:
        """A command-box policy's reference cycle is its library's blend at the command."""
        key = tuple(float(c) for c in command)
        if self.info.library is not None and key != self._command:
            lib = self.info.library
            ref_command = lib.reference_commands(np.array([key]), reach=self.info.library_reach)[0]
            self._cycle, self._command = lib.at(*ref_command).joint_pos, key

    def observation(self, sensors: Sensors, command: np.ndarray) -> np.ndarray:
        """The actor's observation ``(1, d)`` float32, in ``policy.json``'s order."""
        info = self.info
        blocks = actor_observation(
            [n for n, _ in info.actor_terms], base_quat_wxyz=np.asarray(sensors.base_quat_wxyz, dtype=float)[None],
            base_ang_vel=np.asarray(sensors.base_ang_vel, dtype=float)[None], command=np.asarray(command)[None],
            joint_pos=np.asarray(sensors.joint_pos, dtype=float)[None],
            joint_vel=np.asarray(sensors.joint_vel, dtype=float)[None], q_nominal=info.q_nominal,
            last_action=np.asarray(self.last_action)[None], frame=self.frame, cycle_frames=len(info.cycle_q),
            clock_rate=self.clock_rate)
        return np.concatenate(blocks, axis=1).astype(np.float32)

    def actions(self, obs: np.ndarray) -> np.ndarray:
        """The network's raw actions ``(nj,)`` (``(nj + 1,)`` under the learned clock) for one observation."""
        return self._session.run([self._output], {self._input: obs})[0][0].astype(float)

    def step(self, sensors: Sensors, command: np.ndarray) -> np.ndarray:
        """Joint targets [rad] for this control period; advances the phase by one frame (under the learned clock,
        by the rate the policy set; under the steered clock, by its rate after the policy moved it)."""
        self._follow(np.asarray(command, dtype=float))
        a = self.actions(self.observation(sensors, np.asarray(command, dtype=float)))
        if not np.all(np.isfinite(a)):
            raise PlayerError("the policy output NaN or infinity")
        a = np.clip(a, -100.0, 100.0)
        info = self.info
        a, a_clock = a[:info.nj], a[info.nj:]
        targets = self.offset() + info.action_scale * a
        self.last_action = a
        frames = len(info.cycle_q)
        if info.clock_rate_range is None:
            self.frame = (self.frame + 1) % frames
            return targets
        self.clock_rate = float(next_clock_rate(info.clock_kind, self.clock_rate, a_clock[0], info.clock_rate_range,
                                                info.clock_gain, info.control_dt))
        self.frame = float(np.mod(self.frame + self.clock_rate, frames))
        return targets
