"""A robot's control loop around an exported gaitref policy: the template for your own.

    python examples/deploy_loop.py RUN_OR_POLICY.onnx [--seconds 10] [--command 0.4,0,0]

Everything the loop needs comes from two files a training run exports: ``policy.onnx`` (the
network, observation normalisation included) and ``policy.json`` (joint order, nominal posture,
action scale and offset, the reference cycle, the observation layout). It imports neither torch
nor gaitref's training code: only numpy, ONNX Runtime (inside ``gaitref.deploy.controller.PolicyController``)
and, for the stand-in robot below, MuJoCo.

To run it on hardware, replace :class:`SimulatedRobot` with a class that has the same three
methods, talking to your servos and IMU:

- ``read() -> Sensors``: base orientation (quaternion w, x, y, z from the IMU's attitude filter),
  base angular velocity in the base frame (gyro, rad/s), joint positions (rad) and velocities
  (rad/s), in ``policy.json``'s ``joint_names`` order, with the URDF's sign conventions;
- ``write(targets)``: joint position targets (rad) for the servos' own PD loop (training used the
  gains of the robot spec at 200 Hz);
- ``wait()``: block until the next control period (50 Hz: 20 ms). Keep the period steady: the
  policy's phase clock advances one reference frame per call, whatever the wall time.

Before the first real step, bring the robot to the reference's first posture
(``controller.info.cycle_q[0]``) slowly and hold it; the policy was trained from the reference's
moving state, so on hardware start it with the robot held or on a gantry.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from gaitref.deploy.controller import PolicyController, Sensors
from gaitref.deploy.policy_file import policy_files, read_policy_info
from gaitref.deploy.schedule import parse_command

#: Stop (and go limp) when the base tilts more than this from upright [rad].
MAX_TILT_RAD = 1.0


class SimulatedRobot:
    """A stand-in robot: MuJoCo with gaitref's scene, read and written like hardware."""

    def __init__(self, robot_name: str, info) -> None:  # noqa: ANN001
        import mujoco

        from gaitref.deploy.player import SIM_TO_SIM_PHYSICS, start_state
        from gaitref.robot import load_robot
        from gaitref.simulation.scene import SceneIndex, build_model

        robot = load_robot(robot_name)
        self._mujoco = mujoco
        self.model = build_model(robot, SIM_TO_SIM_PHYSICS)  # 2.5 ms steps, 50 solver iterations
        self.data = mujoco.MjData(self.model)
        self.index = SceneIndex(self.model, robot)
        self.substeps = SIM_TO_SIM_PHYSICS.substeps
        start_state(self.model, self.data, self.index, info, 0)  # the reference's state, as training starts

    def read(self) -> Sensors:
        d, i = self.data, self.index
        return Sensors(base_quat_wxyz=d.qpos[3:7].copy(), base_ang_vel=d.qvel[3:6].copy(),
                       joint_pos=d.qpos[i.qpos].copy(), joint_vel=d.qvel[i.dof].copy())

    def write(self, targets: np.ndarray) -> None:
        self.data.ctrl[self.index.actuator] = targets

    def wait(self) -> None:  # simulated time: step the physics through one control period
        self._mujoco.mj_step(self.model, self.data, nstep=self.substeps)

    def base_height(self) -> float:
        return float(self.data.qpos[2])


def tilt(quat_wxyz: np.ndarray) -> float:
    """Angle between the base's z axis and the world's [rad]."""
    w, x, y, z = quat_wxyz / np.linalg.norm(quat_wxyz)
    return float(np.arccos(np.clip(1 - 2 * (x * x + y * y), -1.0, 1.0)))


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("policy", type=Path, help="run folder or policy.onnx (policy.json beside it)")
    p.add_argument("--seconds", type=float, default=10.0)
    p.add_argument("--command", default=None, help="vx,vy,wz; default: the target it was trained for")
    args = p.parse_args(argv)

    onnx_path, json_path = policy_files(args.policy)
    info = read_policy_info(json_path)  # checks the file; raises a one-line error otherwise
    command = np.array(parse_command(args.command) if args.command else info.target)
    controller = PolicyController(onnx_path, info, phase=0)
    robot = SimulatedRobot(info.robot, info)

    steps = round(args.seconds / info.control_dt)
    start = robot.base_height()
    t0 = time.perf_counter()
    for k in range(steps):
        sensors = robot.read()
        if tilt(sensors.base_quat_wxyz) > MAX_TILT_RAD:  # on hardware: torque off, or a safe crouch
            print(f"stopped at {k * info.control_dt:.2f} s: the base tilts more than {MAX_TILT_RAD} rad")
            return 1
        robot.write(controller.step(sensors, command))
        robot.wait()
    wall = time.perf_counter() - t0
    print(f"ran {steps} control steps ({args.seconds:g} s) in {wall:.2f} s wall; base height "
          f"{start:.3f} -> {robot.base_height():.3f} m; policy {wall / steps * 1000:.2f} ms per step incl. physics")
    return 0


if __name__ == "__main__":
    sys.exit(main())
