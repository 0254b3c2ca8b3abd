"""Peer for bench_make.py: placo's walk pattern generator + whole-body IK, 10 s of walk at 50 Hz.

Run as its own process by the benchmark (``python bench/placo_peer.py ROBOT VX DURATION``); prints
one JSON line with the generation time alone (planning + IK of every frame). placo needs frames
named left_foot, right_foot and trunk: they are added to a copy of the robot's URDF with yourdfpy,
at the sole frames of the gaitref spec.
"""

from __future__ import annotations

import json
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def urdf_with_placo_frames(robot_name: str, out_dir: Path) -> Path:
    import yourdfpy

    from gaitref.robot import load_robot_spec

    spec = load_robot_spec(robot_name)
    os.environ["ROS_PACKAGE_PATH"] = ":".join(str(d) for d in spec.package_dirs)
    u = yourdfpy.URDF.load(str(spec.urdf_path), load_meshes=False, build_scene_graph=False)
    extra = {f.name: f for f in spec.extra_frames}
    links = {ln.name for ln in u.robot.links}
    for placo_name, frame in (("left_foot", spec.left_sole), ("right_foot", spec.right_sole),
                              ("trunk", spec.base_link)):
        if placo_name in links:
            continue
        if frame in extra:
            parent, xyz = extra[frame].parent, extra[frame].xyz
        else:
            parent, xyz = frame, (0.0, 0.0, 0.0)
        origin = np.eye(4)
        origin[:3, 3] = xyz
        u.robot.links.append(yourdfpy.Link(name=placo_name))
        u.robot.joints.append(yourdfpy.Joint(name=f"{placo_name}_frame", type="fixed", parent=parent,
                                             child=placo_name, origin=origin))
    out = out_dir / "robot.urdf"
    yourdfpy.URDF(robot=u.robot, load_meshes=False, build_scene_graph=False).write_xml_file(str(out))
    return out


def main() -> None:
    robot_name, vx, duration = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
    import placo

    from gaitref.robot import load_robot, load_robot_spec

    spec = load_robot_spec(robot_name)
    g = spec.gait_defaults
    gr = load_robot(robot_name)  # the robot's nominal CoM height: placo plans the CoM, not the base
    import pinocchio as pin

    com_height = float(pin.centerOfMass(gr.model, gr.data, gr.standing_configuration())[2]) - 0.01
    with tempfile.TemporaryDirectory() as tmp:
        urdf = urdf_with_placo_frames(robot_name, Path(tmp))
        robot = placo.HumanoidRobot(str(urdf), placo.Flags.ignore_collisions)
    t0 = time.perf_counter()
    P = placo.HumanoidParameters()
    ss = g["step_period"] * (1 - g["double_support"])
    P.single_support_duration = ss
    P.single_support_timesteps = 10
    P.double_support_ratio = g["double_support"] / (1 - g["double_support"])
    P.startend_double_support_ratio = 1.5
    P.planned_timesteps = 48
    P.walk_com_height = com_height
    P.walk_foot_height = g["swing_height"]
    P.walk_trunk_pitch = 0.0
    P.walk_foot_rise_ratio = 0.2
    P.feet_spacing = g["foot_spacing"]
    P.foot_length, P.foot_width = 0.1, 0.05
    P.zmp_margin = 0.0
    P.walk_max_dx_forward = 1.0
    solver = placo.KinematicsSolver(robot)
    solver.dt = 0.02
    solver.enable_joint_limits(True)
    solver.mask_fbase(False)
    tasks = placo.WalkTasks()
    tasks.initialize_tasks(solver, robot)
    tasks.reach_initial_pose(np.eye(4), P.feet_spacing, P.walk_com_height, P.walk_trunk_pitch)
    n_steps = int(duration / g["step_period"])
    planner = placo.FootstepsPlannerRepetitive(P)
    planner.configure(vx * g["step_period"], 0.0, 0.0, n_steps)
    fs = planner.plan(placo.HumanoidRobot_Side.left, placo.flatten_on_floor(robot.get_T_world_left()),
                      placo.flatten_on_floor(robot.get_T_world_right()))
    supports = placo.FootstepsPlanner.make_supports(fs, 0.0, True, P.has_double_support(), True)
    wpg = placo.WalkPatternGenerator(robot, P)
    traj = wpg.plan(supports, robot.com_world(), 0.0)
    frames = int(round(duration / 0.02))
    q = np.empty((frames, len(robot.state.q)))
    for k in range(frames):
        t = min(k * 0.02, traj.t_end)
        tasks.update_tasks_from_trajectory(traj, t)
        solver.solve(True)
        robot.update_kinematics()
        q[k] = robot.state.q
    t_gen = time.perf_counter() - t0
    print(json.dumps({"tool": "placo", "robot": robot_name, "frames": frames, "generation_s": t_gen,
                      "t_end": traj.t_end, "com_x_end": float(robot.com_world()[0])}))


if __name__ == "__main__":
    main()
