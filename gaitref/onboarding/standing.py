"""The standing test: a robot's nominal posture held by its PD servos from rest on the floor, in physics
(``gaitref robot check``, and ``robot init``'s choice of damping and gait)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

#: How long the standing test holds the nominal posture [s], and the slip it tolerates [m].
STAND_S = 3.0
STAND_SLIP_M = 0.02


@dataclass
class StandingTest:
    """The nominal posture held by the servos from rest on the floor."""

    stands: bool
    seconds: float
    base_height_start_m: float
    base_height_end_m: float
    foot_slip_m: float


def standing_test(robot: Any, seconds: float = STAND_S, *, model: Any = None) -> StandingTest:
    """Hold the nominal posture from rest, feet on the floor, under the scene's PD servos
    (``model``: the robot's scene with the default physics, if already built)."""
    import mujoco

    from gaitref.simulation.scene import PhysicsConfig, SceneIndex, build_model, place_on_floor, set_state

    physics = PhysicsConfig()
    m = model if model is not None else build_model(robot, physics)
    d = mujoco.MjData(m)
    idx = SceneIndex(m, robot)
    q0 = robot.standing_configuration()
    set_state(m, d, idx, q0[:3] + np.array([0.0, 0.0, 0.05]), q0[3:7], robot.q_nominal)
    place_on_floor(m, d, idx)
    h0 = float(d.qpos[2])
    sole0 = d.site_xpos[idx.sole_site, :2].copy()
    steps = int(round(seconds / m.opt.timestep))
    fell = False
    for _ in range(steps):
        mujoco.mj_step(m, d)
        if not np.all(np.isfinite(d.qpos)) or d.qpos[2] < robot.spec.fall_height:
            fell = True
            break
    slip = float(np.max(np.linalg.norm(d.site_xpos[idx.sole_site, :2] - sole0, axis=1)))
    return StandingTest(stands=not fell and slip <= STAND_SLIP_M, seconds=float(d.time),
                        base_height_start_m=h0, base_height_end_m=float(d.qpos[2]), foot_slip_m=slip)


