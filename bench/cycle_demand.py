"""What a gait library's cycles ask of the servos: each joint's peak speed against its no-load speed, and the torque
the stance legs need to carry the robot's weight against the stall torque.

A position servo cannot turn faster than its no-load speed (where its back-EMF cancels the supply) and has no torque
left near it: a reference whose knee must swing at 1.5 x the no-load speed is one no policy can follow at its rhythm,
whatever it learns. For each library and each command (default: straight at vx* -0.4, -0.3, 0, +0.3, +0.4, +0.5) this
takes the library's cycle (:meth:`GaitLibrary.at`) and prints, for the joint with the highest ratio of each:
- peak |joint speed| / no-load speed (:func:`gaitref.authoring.library.peak_speed_ratio`; the robot's ``v_max``:
  the servo model's V / kt);
- the static stance torque: the weight ``m g`` carried by the feet in contact (shared equally in double support),
  mapped to the joints through each sole's Jacobian (``J^T F``, the legs' own weight and every dynamic load left
  out: a lower bound on the load), at its peak over the cycle, / the stall torque (``tau_max``).

With ``--box``, also how many of the library's grid cycles inside that box exceed some joint's speed limit.

Pinocchio kinematics only, no physics: a second per library. ``--json`` writes the figures, ``--redraw FILE``
prints them again.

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
    from gaitref.authoring.library import peak_speed_ratio

    cycle = lib.at(*command)  # the library's joints are the robot's (load_with_robot checks it)
    names = list(lib.joint_names)
    speed = peak_speed_ratio(robot, cycle.joint_vel)
    torque = np.abs(stance_torque_nm(robot, cycle)).max(axis=0) / robot.tau_max
    rng = cycle.joint_pos.max(axis=0) - cycle.joint_pos.min(axis=0)
    joints = {n: {"range_rad": round(float(rng[k]), 4), "speed_over_no_load": round(float(speed[k]), 3),
                  "stance_torque_over_stall": round(float(torque[k]), 3)} for k, n in enumerate(names)}
    top_speed = max(joints, key=lambda n: joints[n]["speed_over_no_load"])
    top_torque = max(joints, key=lambda n: joints[n]["stance_torque_over_stall"])
    return {"command": list(command), "joints": joints, "fastest": top_speed, "most_loaded": top_torque}


def box_speeds(lib, robot, box: tuple[tuple[float, float], ...]) -> dict:
    """Over the library's reachable grid cycles inside ``box`` ((lo, hi) per vx, vy, wz): how many there are, how
    many ask some joint for more than its speed limit, and the median and highest peak ratio
    (:func:`gaitref.authoring.library.box_speed_demand`)."""
    from gaitref.authoring.library import box_speed_demand

    d = box_speed_demand(lib, robot, tuple(tuple(b) for b in box))
    return {"box": [list(b) for b in box], "cycles": d.cycles, "over_limit": d.over_limit,
            "median_ratio": round(d.median_ratio, 3) if d.cycles else None,
            "max_ratio": round(d.max_ratio, 3) if d.cycles else None}


def print_report(report: list[dict]) -> None:
    """The lines of :func:`main` for its ``--json`` report (one entry per library)."""
    for entry in report:
        print(f"{entry['library']}: " + ", ".join(f"{k} {v}" for k, v in entry["gait"].items()))
        for d in entry["commands"]:
            c = d["command"]
            if "error" in d:
                print(f"  ({c[0]:+.2f}, {c[1]:+.2f}, {c[2]:+.2f}): {d['error']}")
                continue
            j = d["joints"]
            f, t = d["fastest"], d["most_loaded"]
            knees = " / ".join(f"{j[n]['range_rad']:.2f} rad {j[n]['speed_over_no_load'] * 100:.0f} % "
                               f"{j[n]['stance_torque_over_stall'] * 100:.0f} %" for n in j if "knee_pitch" in n)
            print(f"  ({c[0]:+.2f}, {c[1]:+.2f}, {c[2]:+.2f}): fastest {f} {j[f]['speed_over_no_load'] * 100:.0f} % "
                  f"of no-load; most loaded {t} {j[t]['stance_torque_over_stall'] * 100:.0f} % of stall"
                  + (f"; knees (range, speed, torque) {knees}" if knees else ""))
        b = entry.get("box_speeds")
        if b:
            print(f"  the {b['cycles']} reachable grid cycles inside the box {b['box']}: {b['over_limit']} ask some "
                  f"joint for more than its speed limit; peak speed median {b['median_ratio'] * 100:.0f} %, "
                  f"highest {b['max_ratio'] * 100:.0f} %")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("libraries", type=Path, nargs="*", help="gait library files (gaitref make --grid ...)")
    ap.add_argument("--commands", default=DEFAULT_COMMANDS, help="'vx,vy,wz;...' [m/s, m/s, rad/s]")
    ap.add_argument("--box", default=None, help="also count the grid cycles inside this box that exceed a speed "
                    "limit, e.g. 'vx=-0.3:0.5,vy=-0.15:0.15,wz=-0.8:0.8' (gaitref train --commands's form)")
    ap.add_argument("--json", type=Path, default=None, help="write the figures here")
    ap.add_argument("--redraw", type=Path, default=None, help="print the lines of an earlier --json file instead")
    args = ap.parse_args()
    if args.redraw is not None:
        try:
            return print_report(json.loads(args.redraw.read_text()))
        except (OSError, ValueError, KeyError, TypeError) as e:
            raise SystemExit(f"{args.redraw}: not a cycle_demand.py --json file ({e.__class__.__name__})") from None
    if not args.libraries:
        raise SystemExit("give one or more gait library files (or --redraw FILE)")
    from policy_args import held_commands

    from gaitref.authoring.library import load_with_robot
    from gaitref.errors import GaitrefError

    commands = held_commands(args.commands)
    box = None
    if args.box is not None:
        from rl.env.commands import parse_box

        try:
            box = parse_box(args.box)
        except GaitrefError as e:
            raise SystemExit(f"--box: {str(e).removeprefix('--commands: ')}") from None
    report = []
    for path in args.libraries:
        try:
            lib, robot = load_with_robot(path)
        except GaitrefError as e:
            raise SystemExit(f"{path}: {e}") from None
        rows = []
        for c in commands:
            try:
                rows.append(demand(lib, robot, tuple(c)))
            except GaitrefError as e:
                rows.append({"command": [float(x) for x in c], "error": " ".join(str(e).split())})
        report.append({"library": path.name, "gait": lib.meta["gait"], "commands": rows,
                       **({"box_speeds": box_speeds(lib, robot, box)} if box is not None else {})})
    print_report(report)
    if args.json:
        from gaitref.atomic import write_json_atomic

        write_json_atomic(args.json, report)


if __name__ == "__main__":
    main()
