"""The G1's soles standing still and in the reference's first second open loop: their horizontal speed while on
the floor, in training's physics (PGS, 4 iterations) and check's (Newton, 10). Writes standing_creep.json here.

    python docs/results/2026-12-20-g1/standing_creep.py   # a few seconds; `gaitref make --robot g1 --vx 0.4` first
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from gaitref.authoring import reference
from gaitref.authoring.gait import GaitParams
from gaitref.robot import load_robot
from gaitref.simulation.playback import play
from gaitref.simulation.scene import PhysicsConfig

HERE = Path(__file__).parent


def _sole_speed(trace) -> np.ndarray:
    xy = trace.foot_pos[:, :, :2]
    v = np.linalg.norm(np.diff(xy, axis=0), axis=-1) / 0.02
    return v[trace.contact[1:] & trace.contact[:-1]]


def main() -> None:
    robot = load_robot("g1")
    ref = reference.make_reference(robot, GaitParams.for_robot(robot.spec.gait_defaults, vx=0.4))
    out = {}
    for solver, iterations in (("pgs", 4), ("newton", 10)):
        physics = PhysicsConfig(solver=solver, solver_iterations=iterations)
        stand = play(robot, ref, 3.0, hold_first=True, physics=physics)
        walk = play(robot, ref, 1.0, physics=physics)
        out[f"{solver}_{iterations}"] = {
            "standing_3s_sole_speed_mps": float(_sole_speed(stand).mean()),
            "standing_3s_net_drift_mm": [float(d) for d in np.linalg.norm(
                stand.foot_pos[-1, :, :2] - stand.foot_pos[0, :, :2], axis=-1) * 1000],
            "open_loop_1s_sole_speed_mps": float(_sole_speed(walk).mean()),
        }
    xy = ref.foot_pos[:, :, :2]
    held = ref.contact[1:] & ref.contact[:-1]
    out["reference_stance_sole_speed_mps"] = float((np.linalg.norm(np.diff(xy, axis=0), axis=-1) / ref.dt)[held].max())
    (HERE / "standing_creep.json").write_text(json.dumps(out, indent=2))
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
