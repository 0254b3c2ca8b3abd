"""``gaitref robot check``: is a robot spec ready for ``make``, ``check`` and ``train``?

:func:`check_robot` builds both models (Pinocchio for IK, MuJoCo for physics), collects every
problem it can find at once instead of stopping at the first, reports what the MuJoCo import had
to repair, the reach envelope at the spec's default gait (body-height window; vx, vy, wz ranges),
and a standing test (the nominal posture held by the PD servos for a few seconds), with gains to
try when the robot cannot stand. Its verdict says what to do next.
"""

from __future__ import annotations

import fnmatch
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gaitref.errors import GaitParamError, GaitrefError, RobotSpecError
from gaitref.onboarding.standing import STAND_S, STAND_SLIP_M, StandingTest, standing_test  # noqa: F401


@dataclass
class RobotCheckReport:
    """Result of :func:`check_robot` (see the module docstring)."""

    robot: str
    spec_path: str
    problems: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    joints: int = 0
    mass_kg: float = math.nan
    standing_height_m: float = math.nan
    gait_defaults: dict[str, float] = field(default_factory=dict)
    gait_from_geometry: list[str] = field(default_factory=list)
    ranges: dict[str, list[float]] = field(default_factory=dict)
    standing: StandingTest | None = None
    suggested_leg_kp: float | None = None
    verdict: str = ""

    @property
    def ready(self) -> bool:
        return not self.problems and self.standing is not None and self.standing.stands

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["ready"] = self.ready
        return d


def pitch_joints(robot: Any) -> int:
    """Joints of the left leg whose axis is the lateral (y) axis at the nominal posture (hip, knee and
    ankle pitch on most humanoids), from the kinematics rather than the names."""
    import pinocchio as pin

    q = robot.standing_configuration()
    pin.computeJointJacobians(robot.model, robot.data, q)
    count = 0
    for name in robot.spec.left_leg:
        jid = robot.model.getJointId(name)
        J = pin.getJointJacobian(robot.model, robot.data, jid, pin.ReferenceFrame.WORLD)
        axis = J[3:, robot.model.joints[jid].idx_v]
        count += abs(axis[1]) > 0.9 * np.linalg.norm(axis)
    return int(count)


def suggested_leg_kp(robot: Any, mass_kg: float, com_height_m: float) -> float:
    """Stiffness per leg pitch joint [N m/rad] that holds the robot up open loop: the n pitch joints of
    a leg act in series (k / n each leg), the two legs in parallel (2 k / n), against the inverted
    pendulum's m g h; twice that, for margin (the rule behind the G1 spec's gains)."""
    n_pitch = max(1, pitch_joints(robot))
    return float(2.0 * n_pitch * mass_kg * 9.81 * com_height_m / 2.0)


#: Collision geometry this far below the soles, standing, is a problem (it is in the floor from the start) [m].
BELOW_FEET_M = 0.005
_GEOM_KINDS = {2: "sphere", 3: "capsule", 5: "cylinder", 6: "box", 7: "mesh"}


def _geometry_below_the_feet(robot: Any, model: Any) -> list[str]:
    """Problems: collision geometry other than the feet that reaches below the soles in the nominal posture
    (it starts inside the floor, and the first contact step explodes; e.g. a test cylinder of 1 m radius)."""
    import mujoco

    from gaitref.simulation.scene import SceneIndex, geom_bottom, place_on_floor, set_state

    d = mujoco.MjData(model)
    idx = SceneIndex(model, robot)
    q0 = robot.standing_configuration()
    set_state(model, d, idx, q0[:3], q0[3:7], robot.q_nominal)
    place_on_floor(model, d, idx)
    feet = {int(g) for geoms in idx.foot_geoms for g in geoms}
    out = [f"the {side} foot ({frame}) has no collision geometry: it cannot touch the floor; give its link a "
           "<collision> in the URDF" for side, frame, geoms in zip(("left", "right"), (robot.spec.left_sole,
                                                                                   robot.spec.right_sole),
                                                              idx.foot_geoms, strict=True) if len(geoms) == 0]
    for g in range(model.ngeom):
        if model.geom_bodyid[g] == 0 or g in feet or not (model.geom_contype[g] or model.geom_conaffinity[g]):
            continue
        depth = -geom_bottom(model, d, g)
        if depth > BELOW_FEET_M:
            body = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, int(model.geom_bodyid[g]))
            kind = _GEOM_KINDS.get(int(model.geom_type[g]), "geom")
            size = ", ".join(f"{x:.3g}" for x in model.geom_size[g] if x > 0)
            out.append(f"collision {kind} of {body} (size {size} m) reaches {depth * 1000:.0f} mm below the feet in "
                       "the nominal posture: it starts inside the floor; remove it from the URDF or fix its origin")
    return out


def _implausible_inertias(model: Any, height_m: float) -> list[str]:
    """Notes: links whose radius of gyration sqrt(I_max / m) exceeds the robot's standing height."""
    import mujoco

    odd = []
    for b in range(1, model.nbody):
        m, inertia = float(model.body_mass[b]), float(np.max(model.body_inertia[b]))
        if m > 1e-6 and np.sqrt(inertia / m) > height_m:
            odd.append(f"{mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b)} ({m:.3g} kg, {inertia:.3g} kg m^2)")
    if not odd:
        return []
    return [f"{len(odd)} link(s) with an implausible inertia (radius of gyration larger than the robot): "
            + ", ".join(odd[:6]) + (f" and {len(odd) - 6} more" if len(odd) > 6 else "")]


def _unmatched_patterns(robot: Any) -> list[str]:
    out = []
    for i, g in enumerate(robot.spec.actuators):
        for p in g.patterns:
            if not any(fnmatch.fnmatchcase(j, p) for j in robot.joint_names):
                out.append(f"[[actuators]] #{i + 1} pattern {p!r} matches no joint")
    return out


def _stage(rep: RobotCheckReport, what: str, fn: Any, *args: Any) -> Any:
    """``fn(*args)``, or None with the error as a problem and a NOT READY verdict saying ``what`` failed."""
    try:
        return fn(*args)
    except RobotSpecError as e:
        rep.problems.append(str(e))
        rep.verdict = f"NOT READY: {what}; fix the problems above"
        return None


def check_robot(name_or_path: str | Path, *, reach: bool = True) -> RobotCheckReport:
    """Check a robot spec end to end (see the module docstring).

    Every problem of a spec that reads as TOML is a problem of the report (NOT READY), not an exception;
    a spec that cannot be read at all (an unknown name, a missing, binary or non-TOML file) is bad input and
    raises :class:`RobotSpecError`."""
    from gaitref.robot import Robot, read_spec_document, spec_from_document

    path, document = read_spec_document(name_or_path)
    rep = RobotCheckReport(robot=str(name_or_path), spec_path=str(path))
    spec = _stage(rep, "the spec is invalid", spec_from_document, path, document)
    if spec is None:
        return rep
    rep.robot, rep.spec_path = spec.name, str(spec.spec_path)
    robot = _stage(rep, "Pinocchio cannot build the robot from the spec", Robot, spec)
    if robot is None:
        return rep
    rep.joints = robot.nj
    rep.gait_defaults = dict(robot.spec.gait_defaults)
    rep.gait_from_geometry = sorted(robot.gait_from_geometry)
    rep.notes += _unmatched_patterns(robot)
    narrow = [n for n, lo, hi in zip(robot.joint_names, robot.q_min, robot.q_max, strict=True) if not hi - lo > 1e-6]
    if narrow:
        rep.problems.append(f"joints without a range of motion (lower >= upper limit): {narrow}")
    from gaitref.simulation.scene import build_model
    from gaitref.simulation.urdf_import import model_notes

    model = _stage(rep, "MuJoCo cannot build the scene", build_model, robot)
    if model is None:
        return rep
    rep.notes += [f"MuJoCo import: {n}" for n in model_notes(robot)]
    rep.mass_kg = float(model.body_mass.sum())
    rep.standing_height_m = float(robot.standing_configuration()[2])
    rep.problems += _geometry_below_the_feet(robot, model)
    rep.notes += _implausible_inertias(model, rep.standing_height_m)
    if reach:
        rep.ranges = _reach(robot, rep)
    try:
        rep.standing = standing_test(robot, model=model)
    except GaitrefError as e:
        rep.problems.append(f"standing test: {e}")
    if rep.standing is not None and not rep.standing.stands:
        import mujoco

        from gaitref.simulation.scene import SceneIndex, set_state

        d = mujoco.MjData(model)
        q0 = robot.standing_configuration()
        set_state(model, d, SceneIndex(model, robot), q0[:3], q0[3:7], robot.q_nominal)
        rep.suggested_leg_kp = suggested_leg_kp(robot, rep.mass_kg, float(d.subtree_com[0, 2]))
    rep.verdict = _verdict(rep, robot)
    return rep


def _reach(robot: Any, rep: RobotCheckReport) -> dict[str, list[float]]:
    from gaitref.authoring.gait import GaitParams
    from gaitref.authoring.reference import reachable_range

    try:
        params = GaitParams.for_robot(robot.spec.gait_defaults)
    except GaitParamError as e:
        rep.problems.append(f"[gait]: {e}")
        return {}
    out = {}
    search = {"body_height": params.body_height, "vx": 3.0, "vy": 3.0, "wz": 6.0}  # bounds of the search
    for name in ("body_height", "vx", "vy", "wz"):
        lo, hi = reachable_range(robot, params.with_(**{name: search[name]}), name, iterations=8)
        out[name] = [lo, hi]
    if math.isnan(out["body_height"][0]):
        from gaitref.onboarding.gait_search import search_gait

        search = search_gait(robot)
        found = ("gaitref robot init's search finds a gait that works: [gait] "
                 + ", ".join(f"{k} = {v:g}" for k, v in search.gait.items()) if search.gait is not None
                 else f"{search.how}: gaitref cannot walk this robot as its URDF limits it")
        rep.problems.append(f"IK cannot step in place at the default gait (body height {params.body_height:.3f} m, "
                            f"swing height {params.swing_height:.3f} m, foot spacing {params.foot_spacing:.3f} m); "
                            f"{found}")
    elif max(abs(v) for v in out["vx"]) < 0.05:
        rep.problems.append("IK can hardly step at the default gait (|vx| < 0.05 m/s reachable): lower [gait] "
                            "body_height or swing_height")
    return out


def _verdict(rep: RobotCheckReport, robot: Any) -> str:
    if rep.problems:
        return f"NOT READY: {len(rep.problems)} problem(s) above"
    st = rep.standing
    if st is None:
        return "NOT READY: the standing test did not run"
    if not st.stands:
        why = (f"it fell within {st.seconds:.1f} s" if st.base_height_end_m < robot.spec.fall_height
               else f"its feet slid {st.foot_slip_m * 1000:.0f} mm")
        return (f"NOT READY: holding the nominal posture, {why}; try kp >= {rep.suggested_leg_kp:.3g} N m/rad on the "
                "leg pitch joints (hips, knees, ankles), or a less crouched [nominal]")
    vx = rep.ranges.get("vx")
    reach = f"; vx reachable in [{vx[0]:+.2f}, {vx[1]:+.2f}] m/s at the default gait" if vx else ""
    return f"READY: it stands, and make / check / train can run{reach}"
