"""The MuJoCo scene of a robot: one place for the physics and control settings.

Built from the robot's URDF (the same file Pinocchio loads) plus its spec: a free joint on
the base link, a floor, position actuators with the spec's PD gains and the URDF's effort
limits as force limits, joint armature and friction, sole and IMU sites, gyro and
accelerometer. ``gaitref check`` and training use exactly this scene.

Control set-up (the paper's): reference or policy targets at 50 Hz, PD at 200 Hz, i.e. a
physics step of 5 ms and 4 substeps per control step.

Two things keep the model honest enough for a gait to transfer:
- **The legs collide with each other** (every geom of the left leg with every geom of the right
  leg: thighs, shanks, feet), so a policy cannot walk with its feet through the other leg. Links
  of the same leg, and the trunk and arms, collide with the floor only (adjacent links overlap at
  their joints by construction).
- **Servo torque-speed envelope.** A DC servo's available torque falls linearly from its stall
  torque at rest to zero at its no-load speed. With the stall torque tau_s and the no-load speed
  w_0 (an identified servo model's, :mod:`gaitref.servos`, or else the URDF effort and velocity
  limits), that envelope is exactly a PD clipped to +-tau_s plus a back-EMF torque
  -(tau_s / w_0) * qdot outside the clip; the latter (with a servo model's viscous friction) is a
  passive joint damping, integrated implicitly (``Robot.joint_damping``; an actuator group with
  ``envelope = "none"`` and no servo opts out).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import mujoco
import numpy as np

from gaitref.errors import RobotSpecError
from gaitref.robot import Robot
from gaitref.rotations import yaw_quat_xyzw
from gaitref.simulation.urdf_import import urdf_for_mujoco

#: MuJoCo's constraint solvers by name (``PhysicsConfig.solver``).
SOLVERS: dict[str, mujoco.mjtSolver] = {"newton": mujoco.mjtSolver.mjSOL_NEWTON, "pgs": mujoco.mjtSolver.mjSOL_PGS,
                                        "cg": mujoco.mjtSolver.mjSOL_CG}


@dataclass(frozen=True)
class PhysicsConfig:
    """Simulation and control settings shared by ``check`` and training.

    Attributes:
        timestep: physics (and PD) step [s]; 0.005 s = 200 Hz.
        control_dt: period of joint targets [s]; 0.02 s = 50 Hz.
        solver_iterations: constraint solver iterations.
        ls_iterations: line-search iterations of the solver (Newton and CG).
        floor_friction: sliding friction coefficient of the floor [-].
        solver: MuJoCo's constraint solver, one of :data:`SOLVERS` (``newton``, ``pgs``, ``cg``).
    """

    timestep: float = 0.005
    control_dt: float = 0.02
    solver_iterations: int = 10
    ls_iterations: int = 10
    floor_friction: float = 1.0
    solver: str = "newton"

    def __post_init__(self) -> None:
        """A ValueError names an unknown solver, or a control period that is not a whole number of steps."""
        if self.solver not in SOLVERS:
            raise ValueError(f"solver must be one of {', '.join(SOLVERS)} (got {self.solver!r})")
        self.substeps  # noqa: B018 (checks control_dt against timestep)

    @property
    def substeps(self) -> int:
        """Physics steps per control step."""
        n = round(self.control_dt / self.timestep) if self.timestep > 0 else 0
        if n < 1 or abs(n * self.timestep - self.control_dt) > 1e-9:
            raise ValueError(f"control_dt {self.control_dt} s is not a multiple of timestep {self.timestep} s")
        return n


# Collision bits: the floor is 1; the trunk and arms (2) touch the floor only; the left leg (4) and
# the right leg (8) touch the floor and each other, never themselves.
_FLOOR_BIT, _BODY_BIT, _LEFT_LEG_BIT, _RIGHT_LEG_BIT = 1, 2, 4, 8
COLLISION_BITS = {
    "body": (_BODY_BIT, _FLOOR_BIT),
    "left_leg": (_LEFT_LEG_BIT, _FLOOR_BIT | _RIGHT_LEG_BIT),
    "right_leg": (_RIGHT_LEG_BIT, _FLOOR_BIT | _LEFT_LEG_BIT),
}


def _leg_root_body(spec: mujoco.MjSpec, joint_name: str) -> mujoco.MjsBody:
    for body in spec.bodies:
        if any(j.name == joint_name for j in body.joints):
            return body
    raise RobotSpecError(f"leg joint {joint_name!r} is missing from the MuJoCo model")


def build_spec(robot: Robot, physics: PhysicsConfig | None = None) -> mujoco.MjSpec:
    """The editable MuJoCo spec of the robot's scene."""
    physics = physics or PhysicsConfig()
    try:
        spec = mujoco.MjSpec.from_string(urdf_for_mujoco(robot))
    except ValueError as e:
        raise RobotSpecError(f"MuJoCo cannot read {robot.spec.urdf_path}: {e}") from e
    spec.modelname = robot.name
    spec.compiler.discardvisual = False  # URDF visuals are already dropped at parse; keep our floor texture
    opt = spec.option
    opt.timestep = physics.timestep
    opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    opt.solver = SOLVERS[physics.solver]
    opt.iterations = physics.solver_iterations
    opt.ls_iterations = physics.ls_iterations
    # One robot on a floor is one constraint island: discovering islands at every step costs 5 % of the
    # step and changes nothing (bit-identical trajectories, tests/test_honest_model.py).
    opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_ISLAND)
    spec.visual.global_.offwidth = 640
    spec.visual.global_.offheight = 480

    base = spec.body(robot.spec.base_link)
    if base is None:
        raise RobotSpecError(f"base link {robot.spec.base_link!r} is not a MuJoCo body")
    base.add_freejoint(name="root")
    base.add_site(name="imu", pos=[0, 0, 0], size=[0.01, 0.01, 0.01])
    spec.add_sensor(name="gyro", type=mujoco.mjtSensor.mjSENS_GYRO, objtype=mujoco.mjtObj.mjOBJ_SITE, objname="imu")
    spec.add_sensor(name="accelerometer", type=mujoco.mjtSensor.mjSENS_ACCELEROMETER,
                    objtype=mujoco.mjtObj.mjOBJ_SITE, objname="imu")

    extra = {f.name: f for f in robot.spec.extra_frames}
    for side, frame in (("left", robot.spec.left_sole), ("right", robot.spec.right_sole)):
        body = spec.body(frame)
        if body is not None:
            body.add_site(name=f"{side}_sole", pos=[0, 0, 0], size=[0.005, 0.005, 0.005])
        elif frame in extra:
            from gaitref.urdf import rpy_matrix

            fr = extra[frame]
            R, pos = rpy_matrix(fr.rpy), np.array(fr.xyz)
            if fr.parent == robot.spec.base_link and any(robot.spec.base_rpy):  # given in the URDF's base frame
                R_gb = rpy_matrix(robot.spec.base_rpy)
                R, pos = R_gb @ R, R_gb @ pos
            quat = np.zeros(4)
            mujoco.mju_mat2Quat(quat, R.ravel())
            spec.body(fr.parent).add_site(name=f"{side}_sole", pos=pos.tolist(), quat=quat.tolist(),
                                          size=[0.005, 0.005, 0.005])
            if fr.contact_box is not None:  # a foot the URDF gives no collision geometry
                half = np.array(fr.contact_box) / 2.0
                spec.body(fr.parent).add_geom(name=f"{side}_contact_box", type=mujoco.mjtGeom.mjGEOM_BOX,
                                              size=half.tolist(), pos=(pos + R @ [0.0, 0.0, half[2]]).tolist(),
                                              quat=quat.tolist())
        else:
            raise RobotSpecError(f"sole frame {frame!r} is neither a link nor an extra frame")

    for g in spec.geoms:
        g.contype, g.conaffinity = COLLISION_BITS["body"]
        g.rgba = [0.75, 0.75, 0.8, 1.0]
    for side, leg in (("left_leg", robot.spec.left_leg), ("right_leg", robot.spec.right_leg)):
        for g in _leg_root_body(spec, leg[0]).find_all(mujoco.mjtObj.mjOBJ_GEOM):
            g.contype, g.conaffinity = COLLISION_BITS[side]
    by_name = {j.name: j for j in spec.joints}
    for i, name in enumerate(robot.joint_names):
        j = by_name.get(name)
        if j is None:
            raise RobotSpecError(f"joint {name!r} is missing from the MuJoCo model")
        j.armature = float(robot.armature[i])
        j.frictionloss = float(robot.frictionloss[i])
        j.damping = [float(robot.joint_damping[i]), 0.0, 0.0]  # MuJoCo 4: linear, then higher-order terms
        a = spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        a.set_to_position(kp=float(robot.kp[i]), kv=float(robot.kd[i]))
        a.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        a.forcerange = [-float(robot.tau_max[i]), float(robot.tau_max[i])]
        a.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        a.ctrlrange = [float(robot.q_min[i]), float(robot.q_max[i])]

    spec.add_texture(name="grid", type=mujoco.mjtTexture.mjTEXTURE_2D, builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
                     rgb1=[0.25, 0.3, 0.35], rgb2=[0.35, 0.4, 0.45], width=256, height=256)
    mat = spec.add_material(name="grid", texrepeat=[8, 8], reflectance=0.0)
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "grid"
    spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 0.05],
                            material="grid", contype=1, conaffinity=1, priority=1,  # its friction is the contact's
                            friction=[physics.floor_friction, 0.005, 0.0001])
    spec.worldbody.add_light(name="sun", pos=[0, 0, 3], dir=[0, 0, -1],
                             type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL, castshadow=0)
    _add_foot_touch_sensors(spec, robot)
    _add_legs_contact_sensor(spec, robot)
    height = float(robot.standing_configuration()[2])
    base.add_camera(name="track", mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM,
                    pos=[0.0, -2.6 * height, 0.35 * height], xyaxes=[1, 0, 0, 0, 0.15, 1])
    return spec


#: Margin of the touch-sensor boxes around each foot geom [m]: contact points lie on the geom surface.
_TOUCH_MARGIN = 0.005


def _add_foot_touch_sensors(spec: mujoco.MjSpec, robot: Robot) -> None:
    """A touch sensor per foot geom (``left_touch_<i>``, ``right_touch_<i>``): the normal force of the
    contacts inside a box site around the geom (its bounding box plus a margin), in its body."""
    model = spec.compile()
    index = SceneIndex(model, robot)
    for side, geoms in zip(("left", "right"), index.foot_geoms, strict=True):
        for i, g in enumerate(geoms):
            body = spec.body(model.body(int(model.geom_bodyid[g])).name)
            center, half = model.geom_aabb[g, :3], model.geom_aabb[g, 3:]
            quat = model.geom_quat[g]
            R = np.zeros(9)
            mujoco.mju_quat2Mat(R, quat)
            pos = model.geom_pos[g] + R.reshape(3, 3) @ center
            name = f"{side}_touch_{i}"
            body.add_site(name=name, type=mujoco.mjtGeom.mjGEOM_BOX, pos=pos.tolist(), quat=quat.tolist(),
                          size=(half + _TOUCH_MARGIN).tolist(), rgba=[0, 0, 0, 0], group=4)
            spec.add_sensor(name=name, type=mujoco.mjtSensor.mjSENS_TOUCH, objtype=mujoco.mjtObj.mjOBJ_SITE,
                            objname=name)


#: Name of the sensor that counts the contacts between the two legs.
LEGS_CONTACT_SENSOR = "legs_contact"


def _add_legs_contact_sensor(spec: mujoco.MjSpec, robot: Robot) -> None:
    """A MuJoCo contact sensor ``legs_contact`` (``data="found"``): the number of contacts between the subtrees of
    the two legs' root bodies, the contacts :func:`legs_overlap_now_m` reads, computed by the physics itself
    (also in a batch of simulations, where the contact list is not read back). Added after every other sensor, so
    the addresses of those do not move."""
    left = _leg_root_body(spec, robot.spec.left_leg[0]).name
    right = _leg_root_body(spec, robot.spec.right_leg[0]).name
    sensor = spec.add_sensor(name=LEGS_CONTACT_SENSOR, type=mujoco.mjtSensor.mjSENS_CONTACT,
                             objtype=mujoco.mjtObj.mjOBJ_XBODY, objname=left,
                             reftype=mujoco.mjtObj.mjOBJ_XBODY, refname=right)
    # intprm: the data fields (a bit per mjtConDataField: just "found"), the reduction (1: by distance), how many
    # contacts to report (1: "found" still counts them all)
    sensor.intprm[:3] = [1 << int(mujoco.mjtConDataField.mjCONDATA_FOUND), 1, 1]


def scene_xml(robot: Robot, physics: PhysicsConfig | None = None) -> str:
    """MJCF text of the scene, for viewers (``python -m mujoco.viewer --mjcf scene.xml``)."""
    spec = build_spec(robot, physics)
    spec.compile()
    return spec.to_xml()


def build_model(robot: Robot, physics: PhysicsConfig | None = None) -> mujoco.MjModel:
    """Compile the robot's scene."""
    from gaitref.simulation.urdf_import import compile_repairing_meshes

    try:
        return compile_repairing_meshes(robot.spec.urdf_path, robot.spec.package_dirs,
                                        lambda: build_spec(robot, physics).compile())
    except ValueError as e:
        raise RobotSpecError(f"MuJoCo cannot compile the {robot.name} scene: {e}") from e


class SceneIndex:
    """Addresses in a compiled scene, in the robot's joint order.

    Attributes:
        qpos: ``(nj,)`` qpos addresses of the robot joints.
        dof: ``(nj,)`` qvel addresses.
        actuator: ``(nj,)`` actuator ids.
        sole_site: ``(2,)`` site ids of the left and right soles.
        base_body: body id of the base link.
    """

    def __init__(self, model: mujoco.MjModel, robot: Robot) -> None:
        def jid(name: str) -> int:
            i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
            if i < 0:
                raise RobotSpecError(f"joint {name!r} is missing from the MuJoCo model")
            return i

        ids = [jid(n) for n in robot.joint_names]
        self.qpos = np.array([model.jnt_qposadr[i] for i in ids])
        self.dof = np.array([model.jnt_dofadr[i] for i in ids])
        self.actuator = np.array([mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in robot.joint_names])
        self.sole_site = np.array([mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"{s}_sole")
                                   for s in ("left", "right")])
        self.base_body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, robot.spec.base_link)
        self.floor_geom = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
        self._model = model
        self._robot = robot

    @cached_property
    def legs_contact_sensor(self) -> int:
        """``sensordata`` address of the legs' contact count (:data:`LEGS_CONTACT_SENSOR`), -1 without it."""
        i = mujoco.mj_name2id(self._model, mujoco.mjtObj.mjOBJ_SENSOR, LEGS_CONTACT_SENSOR)
        return int(self._model.sensor_adr[i]) if i >= 0 else -1

    def legs_touching(self, sensordata: np.ndarray) -> np.ndarray:
        """``(...)`` bool: the two legs touch each other, from ``sensordata`` ``(..., nsensordata)``
        (all False in a model without the sensor)."""
        adr = self.legs_contact_sensor
        if adr < 0:
            return np.zeros(sensordata.shape[:-1], dtype=bool)
        return sensordata[..., adr] > 0.0

    @cached_property
    def touch_sensors(self) -> tuple[np.ndarray, np.ndarray]:
        """``sensordata`` addresses of each foot's touch sensors (left, right); empty before they are added."""
        m = self._model
        out = []
        for side in ("left", "right"):
            ids = [i for i in range(m.nsensor) if m.sensor(i).name.startswith(f"{side}_touch_")]
            out.append(np.array([m.sensor_adr[i] for i in ids], dtype=int))
        return out[0], out[1]

    def foot_forces(self, sensordata: np.ndarray) -> np.ndarray:
        """Normal contact force on each foot ``(..., 2)`` [N] from ``sensordata`` ``(..., nsensordata)``."""
        left, right = self.touch_sensors
        return np.stack([sensordata[..., left].sum(axis=-1), sensordata[..., right].sum(axis=-1)], axis=-1)

    @cached_property
    def contact_force_threshold(self) -> float:
        """Force above which a foot counts as on the floor [N]: 5 % of the robot's weight."""
        m = self._model
        return 0.05 * float(m.body_subtreemass[self.base_body]) * float(-m.opt.gravity[2])

    @cached_property
    def foot_bodies(self) -> np.ndarray:
        """``(2,)`` ids of the moving bodies that carry the sole sites (static sole links resolve to their parent)."""
        m = self._model
        out = []
        for s in self.sole_site:
            b = int(m.site_bodyid[s])
            while b > 0 and m.body_jntnum[b] == 0:
                b = int(m.body_parentid[b])
            out.append(b)
        return np.array(out)

    @cached_property
    def foot_geoms(self) -> tuple[np.ndarray, np.ndarray]:
        """Geom ids whose contacts count as each foot's (the foot body and its static descendants)."""
        m = self._model
        out = []
        for b in self.foot_bodies:
            bodies = {int(b)}
            for i in range(m.nbody):  # bodies are ordered parents first
                if m.body_parentid[i] in bodies and m.body_jntnum[i] == 0:
                    bodies.add(i)
            out.append(np.array([g for g in range(m.ngeom) if m.geom_bodyid[g] in bodies], dtype=int))
        return out[0], out[1]


def set_state(model: mujoco.MjModel, data: mujoco.MjData, index: SceneIndex, base_pos: np.ndarray,
              base_quat_xyzw: np.ndarray, q: np.ndarray, base_lin_vel: np.ndarray | None = None,
              base_ang_vel_world: np.ndarray | None = None, qd: np.ndarray | None = None) -> None:
    """Set the free joint and the robot joints (robot order); velocities default to zero."""
    mujoco.mj_resetData(model, data)
    data.qpos[:3] = base_pos
    x, y, z, w = base_quat_xyzw
    data.qpos[3:7] = [w, x, y, z]
    data.qpos[index.qpos] = q
    if base_lin_vel is not None:
        data.qvel[:3] = base_lin_vel
    if base_ang_vel_world is not None:  # free-joint angular velocity is in the body frame
        R = np.zeros(9)
        mujoco.mju_quat2Mat(R, data.qpos[3:7])
        data.qvel[3:6] = R.reshape(3, 3).T @ base_ang_vel_world
    if qd is not None:
        data.qvel[index.dof] = qd
    data.ctrl[index.actuator] = q
    mujoco.mj_forward(model, data)


def legs_overlap_now_m(model: mujoco.MjModel, data: mujoco.MjData) -> float:
    """How deep the two legs pass through each other in ``data``'s contacts (after ``mj_forward`` or a step) [m]:
    the deepest contact between a left-leg and a right-leg geom (:data:`COLLISION_BITS`), 0 where they do not
    touch."""
    left, right = COLLISION_BITS["left_leg"][0], COLLISION_BITS["right_leg"][0]
    depth = 0.0
    for c in data.contact[: data.ncon]:
        if {int(model.geom_contype[c.geom1]), int(model.geom_contype[c.geom2])} == {left, right}:
            depth = max(depth, -float(c.dist))
    return depth


def legs_overlap_m(model: mujoco.MjModel, index: SceneIndex, base_pos: np.ndarray, base_yaw: np.ndarray,
                   joint_pos: np.ndarray) -> np.ndarray:
    """:func:`legs_overlap_now_m` in each of ``F`` kinematic postures [m]: the base at ``base_pos`` (F, 3) [m]
    with heading ``base_yaw`` (F,) [rad] and level, the joints at ``joint_pos`` (F, nj) [rad] (robot order).
    A reference whose legs overlap asks for a posture the robot cannot take; the physics pushes the legs apart,
    from a reference start state at once."""
    data = mujoco.MjData(model)
    depth = np.zeros(len(base_pos))
    for k, (pos, quat, q) in enumerate(zip(base_pos, yaw_quat_xyzw(base_yaw), joint_pos, strict=True)):
        set_state(model, data, index, pos, quat, q)
        depth[k] = legs_overlap_now_m(model, data)
    return depth


def place_on_floor(model: mujoco.MjModel, data: mujoco.MjData, index: SceneIndex) -> float:
    """Shift the base vertically so the lowest foot geom just touches z = 0 (the lowest sole frame, for feet
    without collision geometry); returns the shift [m]."""
    lowest = np.inf
    for geoms in index.foot_geoms:
        for g in geoms:
            lowest = min(lowest, geom_bottom(model, data, g))
    if not np.isfinite(lowest):
        lowest = float(data.site_xpos[index.sole_site, 2].min())
    shift = -lowest
    data.qpos[2] += shift
    mujoco.mj_forward(model, data)
    return float(shift)


def geom_bottom(model: mujoco.MjModel, data: mujoco.MjData, g: int) -> float:
    """Lowest world z of geom ``g`` [m] (exact for boxes, spheres, capsules, cylinders and meshes; AABB otherwise)."""
    R = data.geom_xmat[g].reshape(3, 3)
    size = model.geom_size[g]
    t = model.geom_type[g]
    z = data.geom_xpos[g][2]
    if t == mujoco.mjtGeom.mjGEOM_BOX:
        return float(z - np.abs(R[2, :]) @ size)
    if t == mujoco.mjtGeom.mjGEOM_SPHERE:
        return float(z - size[0])
    if t in (mujoco.mjtGeom.mjGEOM_CAPSULE, mujoco.mjtGeom.mjGEOM_CYLINDER):
        axis_z = abs(R[2, 2])
        radial = np.sqrt(max(0.0, 1 - axis_z**2))
        cap = size[0] if t == mujoco.mjtGeom.mjGEOM_CAPSULE else size[0] * radial
        return float(z - axis_z * size[1] - cap)
    if t == mujoco.mjtGeom.mjGEOM_MESH and model.geom_dataid[g] >= 0:  # the lowest vertex, exactly
        m = model.geom_dataid[g]
        start, count = model.mesh_vertadr[m], model.mesh_vertnum[m]
        verts = model.mesh_vert[start:start + count]
        return float(z + (verts @ R[2, :]).min())
    aabb = model.geom_aabb[g]  # center (3), half sizes (3) in the geom frame
    return float(z + (R[2, :] @ aabb[:3]) - np.abs(R[2, :]) @ aabb[3:])


def geom_top(model: mujoco.MjModel, data: mujoco.MjData, g: int) -> float:
    """Highest world z of geom ``g`` [m] (boxes exact; others by their AABB)."""
    R = data.geom_xmat[g].reshape(3, 3)
    if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
        return float(data.geom_xpos[g][2] + np.abs(R[2, :]) @ model.geom_size[g])
    aabb = model.geom_aabb[g]
    return float(data.geom_xpos[g][2] + (R[2, :] @ aabb[:3]) + np.abs(R[2, :]) @ aabb[3:])
