"""What a gait library's cycles ask of the servos: each joint's peak speed against its no-load speed, and the torque
the stance legs need to carry the robot's weight against the stall torque.

A position servo cannot turn faster than its no-load speed (where its back-EMF cancels the supply) and has no torque
left near it: a reference whose knee must swing at 1.5 x the no-load speed is one no policy can follow at its rhythm,
whatever it learns. For each library and each command (default: straight at vx* -0.4, -0.3, 0, +0.3, +0.4, +0.5) this
takes the library's cycle (:meth:`GaitLibrary.at`) and prints, for the joint with the highest ratio of each:
- peak |joint speed| / no-load speed (the robot's ``v_max``: the servo model's V / kt);
- the static stance torque: the weight ``m g`` carried by the feet in contact (shared equally in double support),
  mapped to the joints through each sole's Jacobian (``J^T F``, the legs' own weight and every dynamic load left
  out: a lower bound on the load), at its peak over the cycle, / the stall torque (``tau_max``).

Pinocchio kinematics only, no physics: a second per library. ``--json`` writes the figures.

    python bench/cycle_demand.py runs/lib.npz runs/lib_low.npz --json demand.json
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

DEFAULT_COMMANDS = "-0.4,0,0;-0.3,0,0;0,0,0;0.3,0,0;0.4,0,0;0.5,0,0"


def stance_torque_nm(robot, cycle) -> np.ndarray:
    """``(F, nj)`` joint torques [N m] that hold the robot's weight on the soles in contact at each frame of a
    library cycle (its base level at the cycle's height and yaw), ``J^T F`` with F = m g up, shared equally."""
    import pinocchio as pin

    from gaitref.rotations import yaw_quat_xyzw

    model, data = robot.model, robot.data
    weight_n = pin.computeTotalMass(model) * 9.81
    out = np.zeros((len(cycle.contact), robot.nj))
    for i, down in enumerate(cycle.contact):
        q = robot.configuration(cycle.base_pos[i], yaw_quat_xyzw(np.array(cycle.base_yaw[i])), cycle.joint_pos[i])
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        feet = [s for s in (0, 1) if down[s]]
        for s in feet:
            J = pin.getFrameJacobian(model, data, robot.sole_frame_ids[s], pin.LOCAL_WORLD_ALIGNED)
            wrench = np.array([0.0, 0.0, weight_n / len(feet), 0.0, 0.0, 0.0])
            out[i] += (J.T @ wrench)[6:]
    return out


def demand(lib, robot, command: tuple[float, float, float]) -> dict:
    """The servo demand of the library's cycle at ``command``: per joint, the range [rad], the peak speed over the
    no-load speed and the peak static stance torque over the stall torque."""
    cycle = lib.at(*command)
    names = list(lib.joint_names)
    index = [list(robot.joint_names).index(n) for n in names]
    speed = np.abs(cycle.joint_vel).max(axis=0) / robot.v_max[index]
    torque = np.abs(stance_torque_nm(robot, cycle)).max(axis=0)[index] / robot.tau_max[index]
    rng = cycle.joint_pos.max(axis=0) - cycle.joint_pos.min(axis=0)
    joints = {n: {"range_rad": round(float(rng[k]), 4), "speed_over_no_load": round(float(speed[k]), 3),
                  "stance_torque_over_stall": round(float(torque[k]), 3)} for k, n in enumerate(names)}
    top_speed = max(joints, key=lambda n: joints[n]["speed_over_no_load"])
    top_torque = max(joints, key=lambda n: joints[n]["stance_torque_over_stall"])
    return {"command": list(command), "joints": joints, "fastest": top_speed, "most_loaded": top_torque}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("libraries", type=Path, nargs="+", help="gait library files (gaitref make --grid ...)")
    ap.add_argument("--commands", default=DEFAULT_COMMANDS, help="'vx,vy,wz;...' [m/s, m/s, rad/s]")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    from policy_args import held_commands

    from gaitref.authoring.library import load_with_robot
    from gaitref.errors import GaitrefError

    commands = held_commands(args.commands)
    report = []
    for path in args.libraries:
        try:
            lib, robot = load_with_robot(path)
        except GaitrefError as e:
            raise SystemExit(f"{path}: {e}") from None
        shape = lib.meta["gait"] if "gait" in lib.meta else {}
        print(f"{path}: " + ", ".join(f"{k} {v}" for k, v in shape.items()))
        rows = []
        for c in commands:
            try:
                d = demand(lib, robot, tuple(c))
            except GaitrefError as e:
                print(f"  ({c[0]:+.2f}, {c[1]:+.2f}, {c[2]:+.2f}): {e}")
                continue
            j = d["joints"]
            f, t = d["fastest"], d["most_loaded"]
            knee = [n for n in j if "knee_pitch" in n]
            knees = " / ".join(f"{j[n]['range_rad']:.2f} rad {j[n]['speed_over_no_load'] * 100:.0f} % "
                               f"{j[n]['stance_torque_over_stall'] * 100:.0f} %" for n in knee)
            print(f"  ({c[0]:+.2f}, {c[1]:+.2f}, {c[2]:+.2f}): fastest {f} {j[f]['speed_over_no_load'] * 100:.0f} % "
                  f"of no-load; most loaded {t} {j[t]['stance_torque_over_stall'] * 100:.0f} % of stall"
                  + (f"; knees (range, speed, torque) {knees}" if knee else ""))
            rows.append(d)
        report.append({"library": str(path), "gait": shape, "commands": rows})
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(report, indent=1) + "\n")


if __name__ == "__main__":
    main()
