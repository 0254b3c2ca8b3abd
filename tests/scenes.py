"""Test helper: a robot's MuJoCo scene in its standing configuration."""

from __future__ import annotations

import mujoco

from gaitref.robot import Robot
from gaitref.simulation.scene import SceneIndex, build_model, place_on_floor, set_state


def standing(robot: Robot, *, on_floor: bool = True) -> tuple[mujoco.MjModel, mujoco.MjData, SceneIndex]:
    """Model, data in the nominal standing configuration (feet on the floor unless ``on_floor`` is False,
    kinematics computed) and the scene index."""
    m = build_model(robot)
    d = mujoco.MjData(m)
    idx = SceneIndex(m, robot)
    q = robot.standing_configuration()
    set_state(m, d, idx, q[:3], q[3:7], q[7:])
    if on_floor:
        place_on_floor(m, d, idx)
    mujoco.mj_forward(m, d)
    return m, d, idx
