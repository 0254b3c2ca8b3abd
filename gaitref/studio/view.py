"""The robot and the reference's paths in a viser scene.

:class:`RobotView` draws a robot from the MuJoCo model gaitref simulates (so the studio shows the same
bodies ``check`` and ``play`` do): each body a scene frame, each geom a mesh under it (the model's own
meshes where it has them, boxes, spheres, capsules and cylinders otherwise). Posing the robot moves the
body frames only. :func:`draw_paths` draws the body and sole paths (the quintic Bezier splines sampled at
the reference rate) and their keyframes.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from gaitref.authoring.keyframes import APEX, BODY, LEFT, LIFT_OFF, RIGHT, TOUCH_DOWN, Keyframes, TaskPath
from gaitref.simulation.scene import SceneIndex, set_state

#: Colours [0-255] of the drawing.
BODY_GREY = (170, 178, 190)
LIMIT_RED = (230, 40, 40)
PART_COLORS = {BODY: (214, 39, 40), LEFT: (31, 119, 180), RIGHT: (44, 160, 44)}
KIND_COLORS = {LIFT_OFF: (255, 160, 0), APEX: (140, 60, 200), TOUCH_DOWN: (20, 20, 20)}
UNREACHABLE_RED = (255, 0, 0)


def geom_mesh(model: mujoco.MjModel, g: int) -> tuple[np.ndarray, np.ndarray] | None:
    """(vertices ``(V, 3)`` [m], faces ``(F, 3)``) of geom ``g`` in its own frame; None for planes and
    height fields."""
    import trimesh

    kind, size = int(model.geom_type[g]), model.geom_size[g]
    if kind == mujoco.mjtGeom.mjGEOM_MESH:
        m = int(model.geom_dataid[g])
        v0, nv = model.mesh_vertadr[m], model.mesh_vertnum[m]
        f0, nf = model.mesh_faceadr[m], model.mesh_facenum[m]
        return model.mesh_vert[v0:v0 + nv].copy(), model.mesh_face[f0:f0 + nf].copy()
    if kind == mujoco.mjtGeom.mjGEOM_BOX:
        t = trimesh.creation.box(extents=2 * size)
    elif kind == mujoco.mjtGeom.mjGEOM_SPHERE:
        t = trimesh.creation.icosphere(subdivisions=2, radius=size[0])
    elif kind == mujoco.mjtGeom.mjGEOM_ELLIPSOID:
        t = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
        t.apply_scale(size)
    elif kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
        t = trimesh.creation.capsule(height=2 * size[1], radius=size[0], count=[12, 12])
    elif kind == mujoco.mjtGeom.mjGEOM_CYLINDER:
        t = trimesh.creation.cylinder(radius=size[0], height=2 * size[1], sections=16)
    else:
        return None
    return np.asarray(t.vertices, dtype=np.float32), np.asarray(t.faces, dtype=np.int32)


class RobotView:
    """A robot of ``model`` drawn under ``root`` in ``server``'s scene.

    Args:
        server: a ``viser.ViserServer``.
        model: the robot's MuJoCo model (:func:`gaitref.simulation.scene.build_model`).
        robot: its :class:`gaitref.robot.Robot` (joint order of the poses).
        root: the scene name of this copy (two copies side by side: ``/kinematic``, ``/physics``).
        offset_m: where this copy stands, world [m].
        color: its geoms' colour.
    """

    def __init__(self, server: Any, model: mujoco.MjModel, robot: Any, root: str, *,
                 offset_m: tuple[float, float, float] = (0.0, 0.0, 0.0), color: tuple[int, int, int] = BODY_GREY,
                 opacity: float | None = None) -> None:
        self.server, self.model, self.robot, self.root = server, model, robot, root
        self.data = mujoco.MjData(model)
        self.index = SceneIndex(model, robot)
        self.offset = np.asarray(offset_m, dtype=float)
        self.color = color
        self.frames: dict[int, Any] = {}
        self.geoms: dict[int, list[Any]] = {}
        #: the copy's root frame: hiding it hides the robot
        self.root_frame = server.scene.add_frame(root, show_axes=False, position=self.offset)
        for g in range(model.ngeom):
            b = int(model.geom_bodyid[g])
            if b == 0:  # the world: floor and lights
                continue
            mesh = geom_mesh(model, g)
            if mesh is None:
                continue
            if b not in self.frames:
                self.frames[b] = server.scene.add_frame(f"{root}/body{b}", show_axes=False)
            h = server.scene.add_mesh_simple(f"{root}/body{b}/geom{g}", mesh[0], mesh[1], color=color,
                                             opacity=opacity, position=model.geom_pos[g], wxyz=model.geom_quat[g],
                                             cast_shadow=False, receive_shadow=False)
            self.geoms.setdefault(b, []).append(h)
        # the body each robot joint moves
        self.joint_body = np.array([model.jnt_bodyid[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n)]
                                    for n in robot.joint_names])
        self._red: set[int] = set()

    def pose_qpos(self, qpos: np.ndarray, at_limit: np.ndarray | None = None) -> None:
        """Pose the robot at MuJoCo ``qpos``; bodies of joints flagged in ``at_limit`` ``(nj,)`` turn red."""
        self.data.qpos[:] = qpos
        mujoco.mj_kinematics(self.model, self.data)
        with self.server.atomic():
            for b, h in self.frames.items():
                h.position = self.data.xpos[b]
                h.wxyz = self.data.xquat[b]
            red = set(self.joint_body[np.asarray(at_limit, dtype=bool)].tolist()) if at_limit is not None else set()
            for b in red ^ self._red:
                for h in self.geoms.get(b, []):
                    h.color = LIMIT_RED if b in red else self.color
            self._red = red

    def pose(self, base_pos: np.ndarray, base_quat_xyzw: np.ndarray, q: np.ndarray,
             at_limit: np.ndarray | None = None) -> None:
        """Pose the robot: base position, world [m], base orientation (x, y, z, w), joints (robot order) [rad]."""
        set_state(self.model, self.data, self.index, np.asarray(base_pos), np.asarray(base_quat_xyzw), np.asarray(q))
        self.pose_qpos(self.data.qpos.copy(), at_limit)


def _polyline(points: np.ndarray) -> np.ndarray:
    """``(n, 3)`` points -> ``(n - 1, 2, 3)`` segments."""
    return np.stack([points[:-1], points[1:]], axis=1)


def draw_paths(server: Any, root: str, path: TaskPath, keyframes: Keyframes, *,
               failed_frame: int | None = None) -> None:
    """The body and sole paths (one line each, the splines sampled at the reference rate) and their
    keyframes (lift-off orange, apex purple, touch-down black, body knots red); the first frame IK could not
    realise as red spheres on its targets. Replaces what was drawn under ``root``."""
    server.scene.add_line_segments(f"{root}/body_path", _polyline(path.base_pos), PART_COLORS[BODY], thickness=0.004)
    for side, name in ((LEFT, "left"), (RIGHT, "right")):
        server.scene.add_line_segments(f"{root}/{name}_path", _polyline(path.foot_pos[:, side - 1]),
                                       PART_COLORS[side], thickness=0.004)
    table = keyframes.table
    feet = table[table[:, 1] != BODY]
    colors = np.array([KIND_COLORS.get(int(k), (0, 0, 0)) for k in feet[:, 2]], dtype=np.uint8)
    server.scene.add_point_cloud(f"{root}/keyframes", feet[:, 3:6].astype(np.float32), colors, point_size=0.012,
                                 point_shape="circle")
    body = table[table[:, 1] == BODY]
    server.scene.add_point_cloud(f"{root}/body_knots", body[:, 3:6].astype(np.float32), PART_COLORS[BODY],
                                 point_size=0.01, point_shape="diamond")
    if failed_frame is not None and 0 <= failed_frame < len(path.time):
        targets = np.vstack([path.base_pos[failed_frame], path.foot_pos[failed_frame]]).astype(np.float32)
        server.scene.add_point_cloud(f"{root}/unreachable", targets, UNREACHABLE_RED, point_size=0.03,
                                     point_shape="circle")
    else:
        server.scene.add_point_cloud(f"{root}/unreachable", np.zeros((0, 3), np.float32), UNREACHABLE_RED,
                                     point_size=0.03, visible=False)
