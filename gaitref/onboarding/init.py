"""``gaitref robot init``: a first robot spec from a URDF alone.

:func:`init_spec` reads the URDF's structure (yourdfpy), kinematics (Pinocchio, fixed base, all joints at
zero) and collision geometry (MuJoCo, through the same import the scene uses) and writes a commented spec:

- a URDF modelled with another axis up (a human model's y) is turned so that z is up (``base_rpy``);
- the base is the URDF's root link; the feet are the lowest leaf link on each side (+y left),
  the legs the moving joints from the root down to them, hip first; a robot whose limbs start above the
  base (arms on a torso) or whose legs have fewer than 5 or more than 7 joints is refused with the reason;
- sole frames at the lowest collision point of each foot, centred on the foot's bottom; a foot without
  collision geometry gets a ``contact_box`` (the bounds of its visual geometry, else sized from the leg);
- the layout is checked: feet below the base, the left foot at +y; a base whose x axis points
  backwards (the leg at +y named right) gets ``base_rpy = [0, 0, pi]``, and sole frames are turned
  where the foot links are, so that they point forward;
- a nominal posture from IK: the feet flat under the hips with the hips 4 % of the leg length lower
  than with straight legs; its standing height, and a fall height at 60 % of it;
- armature kp x (5 ms)^2 per group, so that the PD stays stable at the physics step on light links;
- one actuator group for the legs with kp from the m g h rule (:func:`gaitref.onboarding.check.suggested_leg_kp`),
  one for everything else at half of it; kd the first of kp / 50, kp x 0.13 sqrt(h / g) (a damping
  time that scales with the pendulum's) and kp / 12 with which a 3 s standing test stands;
- a ``[gait]`` found by :func:`gaitref.onboarding.gait_search.search_gait` (the leg length's default
  where it works: IK reaches stepping in place and a modest forward, sideways and turning walk with a
  margin, and it stands), or none, with a note naming the joint limit that prevents every shape tried.
"""

from __future__ import annotations

import functools
import re
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from gaitref.errors import RobotSpecError
from gaitref.urdf import matrix_rpy as _matrix_rpy
from gaitref.urdf import read_urdf_robot
from gaitref.urdf import rpy_matrix as _rpy_matrix

#: Crouch of the nominal posture: hip drop below straight legs, as a fraction of the leg length.
CROUCH = 0.02
FALL_FRACTION = 0.6
#: kd / kp = KD_TIME x sqrt(h / g): kp / 50 for MOS (h = 0.22 m), about kp / 25 for a 0.9 m Talos.
KD_TIME = 0.13
#: Armature = kp x ARMATURE_STEP_S^2, so that a stiff PD on a light link stays stable at the 5 ms physics
#: step (sqrt(kp / armature) x dt <= 1); about the reflected rotor inertia of real servos (MOS 0.001, G1 0.017).
ARMATURE_STEP_S = 0.005


def _joints(urdf: Any) -> dict[str, dict]:
    """Joint name -> its type, parent and child link, from yourdfpy's robot model."""
    return {j.name: {"type": j.type, "parent": j.parent, "child": j.child} for j in urdf.joints}


def _zero_outside_limits(urdf: Any) -> dict[str, float]:
    """Joints whose range excludes zero -> a posture inside it (the nearer limit, 5 % of the range in)."""
    out = {}
    for j in urdf.joints:
        lim = j.limit
        if j.type not in ("revolute", "prismatic") or lim is None:
            continue
        lo, hi = float(lim.lower or 0.0), float(lim.upper or 0.0)
        if hi > lo and not lo <= 0.0 <= hi:
            out[j.name] = lo + 0.05 * (hi - lo) if lo > 0 else hi - 0.05 * (hi - lo)
    return out


def _without_limits(urdf: Any) -> set[str]:
    """Moving joints whose URDF <limit> gives no positive effort or velocity."""
    return {j.name for j in urdf.joints if j.type in ("revolute", "prismatic", "continuous")
            and not (j.limit is not None and (j.limit.effort or 0) > 0 and (j.limit.velocity or 0) > 0)}


def _chain(joints: dict[str, dict], root_link: str, link: str) -> list[str]:
    """Moving joints from ``root_link`` down to ``link``, root first."""
    by_child = {j["child"]: (name, j) for name, j in joints.items()}
    chain = []
    while link != root_link:
        if link not in by_child:
            raise RobotSpecError(f"link {link!r} is not below the root {root_link!r}")
        name, j = by_child[link]
        if j["type"] not in ("fixed", "floating", "planar"):
            chain.append(name)
        link = j["parent"]
    return chain[::-1]


def _named_side(name: str) -> str | None:
    """``"left"`` / ``"right"`` if a link name says which side it is on (``left_foot``, ``leg_left_6``,
    ``l_ankle``, ``LAnkle``), else None."""
    spaced = re.sub(r"([A-Z])([A-Z][a-z])", r"\1_\2", re.sub(r"([a-z0-9])([A-Z])", r"\1_\2", name))
    tokens = re.split(r"[^a-z0-9]+", spaced.lower())
    left, right = {"left", "l"} & set(tokens), {"right", "r"} & set(tokens)
    if left and not right:
        return "left"
    if right and not left:
        return "right"
    return None


#: A limb reaches the ground when its lowest point is within this fraction of the base height above the
#: robot's lowest point, all joints at zero (a humanoid's hands hang far higher).
GROUND_FRACTION = 0.25


def _limbs(chains: dict[str, list[str]]) -> list[list[str]]:
    """Group leaf links into limbs: two leaves are on one limb when their chains from the root share more
    than half of the shorter chain (a foot and its toe, not a left and a right leg below a waist joint)."""
    groups: list[list[str]] = []
    for leaf, chain in chains.items():
        for g in groups:
            other = chains[g[0]]
            shared = next((i for i, (a, b) in enumerate(zip(chain, other, strict=False)) if a != b),
                          min(len(chain), len(other)))
            if shared > min(len(chain), len(other)) / 2:
                g.append(leaf)
                break
        else:
            groups.append([leaf])
    return groups


def _check_two_legs(urdf_path: Path, joints: dict[str, dict], base: str, leaves: list[str],
                    lowest: Any, base_z: float, joint_z: Any) -> None:
    """Raise :class:`RobotSpecError` unless exactly two limbs (of at least 3 joints) reach the ground with
    all joints at zero: gaitref onboards bipeds; the message lists the limbs it found and their joints."""
    chains = {n: _chain(joints, base, n) for n in leaves}
    chains = {n: c for n, c in chains.items() if len(c) >= 3}
    if not chains:
        return  # no legs at all: the per-side search below names the side it lacks
    z = {n: lowest(n)[0] for n in chains}
    ground = min(z.values())
    # a limb that starts well above the base is an arm, however low its hand hangs (a torso on a fixed base)
    top = base_z + GROUND_FRACTION * max(base_z - ground, 0.0)
    arms = {n for n, c in chains.items() if joint_z(c[0]) > top}
    if arms and len(arms) == len(chains):
        starts = sorted({chains[n][0] for n in arms})
        raise RobotSpecError(f"{urdf_path}: not a biped: no limb hangs from the base (its root link {base!r}); the "
                             f"limbs that reach down start above it ({', '.join(starts[:4])}): arms, not legs; "
                             "gaitref onboards robots that stand on two legs")
    chains = {n: c for n, c in chains.items() if n not in arms}
    z = {n: z[n] for n in chains}
    ground = min(z.values())
    touching = {n: c for n, c in chains.items() if z[n] <= ground + GROUND_FRACTION * max(base_z - ground, 0.0)}
    limbs = _limbs(touching)
    if len(limbs) == 2:
        return
    feet = [min(g, key=z.get) for g in limbs]
    found = "; ".join(f"{f} ({len(touching[f])} joints: {', '.join(touching[f])})" for f in feet)
    hint = " (all joints at zero; is the URDF's z axis up?)" if len(limbs) < 2 else ""
    raise RobotSpecError(f"{urdf_path}: not a biped: {len(limbs)} limb{'s' if len(limbs) > 1 else ''} reach"
                         f"{'' if len(limbs) > 1 else 'es'} the ground{hint} ({found}); gaitref onboards robots "
                         "that stand on two legs")


def _up_axis_rpy(pos: dict[str, np.ndarray], leaves: list[str]) -> tuple[float, float, float]:
    """The rotation (URDF roll, pitch, yaw) that turns a URDF modelled with another axis than z up (a human
    model with y up) so that z is up: (0, 0, 0) unless the robot's longest extent, all joints at zero, is
    along x or y (not z, by a third) with two or more leaf links (the feet) at one end of it, which is then
    down."""
    from scipy.spatial.transform import Rotation

    points = np.array(list(pos.values()))
    span = points.max(axis=0) - points.min(axis=0)
    axis = int(np.argmax(span))

    def at_low_end(axis: int, sign: float) -> int:
        """Leaf links within 5 % of the extent of the low end of ``sign`` x ``axis``."""
        low = min(sign * pos[n][axis] for n in leaves if n in pos)
        return sum(sign * pos[n][axis] <= low + 0.05 * span[axis] for n in leaves if n in pos)

    if axis == 2 or span[2] > 0.66 * span[axis] or at_low_end(2, 1.0) >= 2:  # feet at the bottom: z is up
        return (0.0, 0.0, 0.0)
    count, sign = max((at_low_end(axis, sign), sign) for sign in (1.0, -1.0))
    if count < 2:
        return (0.0, 0.0, 0.0)
    up = np.zeros(3)
    up[axis] = sign  # the feet are at the low end of sign x axis: that direction is up
    R = Rotation.align_vectors([[0.0, 0.0, 1.0]], [up])[0].as_matrix()
    return _matrix_rpy(R)


def _toml_list(names: list[str]) -> str:
    return "[" + ", ".join(f'"{n}"' for n in names) + "]"


def init_spec(urdf_path: str | Path, *, name: str | None = None,
              spec_dir: str | Path | None = None) -> tuple[str, list[str]]:
    """A first spec for ``urdf_path`` as TOML text, and notes on what it could not decide.

    ``spec_dir`` is where the spec will be written (the URDF path in it is made relative to it).
    Raises :class:`RobotSpecError` when the URDF has no two legs to find.
    """
    import mujoco
    import pinocchio as pin

    from gaitref.robot import _captured_stderr
    from gaitref.simulation.scene import geom_bottom
    from gaitref.simulation.urdf_import import compile_repairing_meshes, prepare_urdf_file

    urdf_path = Path(urdf_path).resolve()
    urdf = read_urdf_robot(urdf_path)
    notes: list[str] = []
    joints = _joints(urdf)
    links = [link.name for link in urdf.links]
    children = {j["child"] for j in joints.values()}
    roots = [n for n in links if n not in children]
    if len(roots) != 1:
        raise RobotSpecError(f"{urdf_path}: expected one root link, found {roots}")
    base = roots[0]
    parents = {j["parent"] for j in joints.values()}
    leaves = [n for n in links if n not in parents]
    try:
        with _captured_stderr():
            model = pin.buildModelFromUrdf(str(urdf_path))
    except (RuntimeError, ValueError) as e:
        raise RobotSpecError(f"Pinocchio cannot load {urdf_path}: {' '.join(str(e).split())}") from e
    data = model.createData()
    q0 = pin.neutral(model)

    def link_positions() -> dict[str, np.ndarray]:
        pin.framesForwardKinematics(model, data, q0)
        return {n: data.oMf[model.getFrameId(n)].translation.copy() for n in links if model.existFrame(n)}

    pos = link_positions()
    up_rpy = _up_axis_rpy(pos, leaves)
    if any(up_rpy):  # the URDF's z axis is not up: re-express its base so that it is, and say so
        from gaitref.urdf import reoriented_urdf_text

        with _captured_stderr():
            model = pin.buildModelFromXML(reoriented_urdf_text(urdf_path, base, up_rpy))
        data = model.createData()
        pos = link_positions()
        notes.append(f"the URDF's up axis is not z (its longest extent, with two feet at the bottom end): the spec "
                     f"turns gaitref's base frame by rpy ({', '.join(f'{x:.4f}' for x in up_rpy)}) so that z is up")

    # collision geometry, through the scene's own URDF import (fixed base at the origin, joints at 0)
    import_notes: list[str] = []

    def compiled() -> Any:
        text, import_notes[:] = prepare_urdf_file(urdf_path, (urdf_path.parent,), base if any(up_rpy) else None,
                                                  0.01, base_rpy=up_rpy)
        return mujoco.MjModel.from_xml_string(text)

    try:
        mj = compile_repairing_meshes(urdf_path, (urdf_path.parent,), compiled)
    except ValueError as e:
        raise RobotSpecError(f"MuJoCo cannot read {urdf_path}: {' '.join(str(e).split())}") from e
    notes += [f"MuJoCo import: {n}" for n in import_notes]
    md = mujoco.MjData(mj)
    mujoco.mj_forward(mj, md)

    @functools.cache
    def lowest(link: str) -> tuple[float, np.ndarray | None]:
        """Lowest collision point of ``link``'s foot (the link, or its nearest ancestor with collision
        geometry, with the links fixed below it): (z, xy centre of the geoms within 5 mm of the bottom)."""
        b = mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_BODY, link)
        if b < 0:
            return float(pos.get(link, np.zeros(3))[2]), None

        def geoms_of(body: int) -> list[int]:
            bodies = {body} | {i for i in range(mj.nbody) if mj.body_parentid[i] == body and mj.body_jntnum[i] == 0}
            return [g for g in range(mj.ngeom) if mj.geom_bodyid[g] in bodies]

        geoms = geoms_of(b)
        while not geoms and b > 0 and mj.body_jntnum[b] == 0:  # a sole link fixed below the foot
            b = int(mj.body_parentid[b])
            geoms = geoms_of(b)
        if not geoms:
            return float(md.xpos[b][2]), None
        bottoms = np.array([geom_bottom(mj, md, g) for g in geoms])
        zmin = float(bottoms.min())
        low = [g for g, z in zip(geoms, bottoms, strict=True) if z <= zmin + 0.005]
        return zmin, np.mean([md.geom_xpos[g][:2] for g in low], axis=0)

    _check_two_legs(urdf_path, joints, base, [n for n in leaves if n in pos], lowest, float(pos[base][2]),
                    lambda joint: float(pos[joints[joint]["child"]][2]) if joints[joint]["child"] in pos else 0.0)
    feet = {}
    for side, sign in (("left", 1.0), ("right", -1.0)):
        cands = [n for n in leaves if n in pos and sign * pos[n][1] > 1e-3 and len(_chain(joints, base, n)) >= 3]
        if not cands:
            raise RobotSpecError(f"{urdf_path}: no {side} leg found (a leaf link at {'+' if sign > 0 else '-'}y "
                                 "with at least 3 joints from the root)")
        feet[side] = min(cands, key=lambda n: lowest(n)[0])
    base_rpy, flipped = (0.0, 0.0, 0.0), False
    # the leg at +y named right: the base's x axis points backwards; turn gaitref's base frame by pi
    if _named_side(feet["left"]) == "right" and _named_side(feet["right"]) != "right":
        feet = {"left": feet["right"], "right": feet["left"]}
        base_rpy, flipped = (0.0, 0.0, float(np.pi)), True
        notes.append("the leg at +y of the URDF's base frame is named right: its x axis points backwards; the spec "
                     "turns gaitref's base frame by pi (base_rpy) so that forward is forward")
    R_bg = _rpy_matrix(base_rpy).T  # gaitref's base frame in the (up-turned) URDF base frame
    base_rpy = _matrix_rpy(_rpy_matrix(base_rpy) @ _rpy_matrix(up_rpy))  # R_gb: the URDF's base in gaitref's
    legs = {s: _chain(joints, base, f) for s, f in feet.items()}
    # a foot link is often a fixed child (a sole link) of the last moving link: walk up to a body with geometry
    if len(legs["left"]) != len(legs["right"]):
        raise RobotSpecError(f"{urdf_path}: the legs have {len(legs['left'])} and {len(legs['right'])} joints")
    if not 5 <= len(legs["left"]) <= 7:
        raise RobotSpecError(f"{urdf_path}: legs of {len(legs['left'])} joints ({', '.join(legs['left'])}): gaitref's "
                             "IK drives legs of 5 to 7 (hip roll and pitch, knee, ankle pitch and roll, and a hip or "
                             "ankle yaw); with fewer a foot cannot be held flat on the floor while the body moves, "
                             "with more the extra joints need a [legs] chosen by hand")
    base_z = float(pos[base][2])
    soles, sole_rpy, boxes, bottom = {}, {}, {}, {}
    for side, foot in feet.items():
        z, xy = lowest(foot)
        T = data.oMf[model.getFrameId(foot)]
        if xy is None:  # no collision geometry: a contact box from the foot's visual geometry, or its size
            z, xy, boxes[side], how = _contact_box(urdf, urdf_path, foot, T, base_z - z, model, data)
            notes.append(f"{foot} has no collision geometry: the spec gives its sole frame a contact box of "
                         f"{' x '.join(f'{x * 1000:.0f}' for x in boxes[side])} mm ({how}); the scene adds it")
        if z >= base_z:
            raise RobotSpecError(f"{urdf_path}: the {side} foot is not below the base: the base's z axis does not "
                                 "point up")
        bottom[side] = z
        world = np.array([*xy, z])
        soles[side] = T.rotation.T @ (world - T.translation)
        sole_rpy[side] = _matrix_rpy(T.rotation.T @ R_bg)  # the sole frame points forward, flat
    leg_length = float(np.mean([pos[base][2] - bottom[s] for s in feet]))

    name = name or re.sub(r"[^a-z0-9_]+", "_", (urdf.name or urdf_path.stem).lower()).strip("_") or "robot"
    spec_dir = Path(spec_dir).resolve() if spec_dir is not None else urdf_path.parent
    urdf_ref = _urdf_reference(urdf_path, spec_dir)
    moving = [n for n, j in joints.items() if j["type"] not in ("fixed", "floating", "planar")]
    leg_set = set(legs["left"] + legs["right"])
    others = [n for n in moving if n not in leg_set]

    sole_names = {s: next(n for n in (f"{s}_sole", f"gaitref_{s}_sole", f"gaitref_{s}_sole_frame")
                          if n not in links) for s in ("left", "right")}

    inside = _zero_outside_limits(urdf)
    unlimited = _without_limits(urdf)

    def limits(joint_names: list[str] | set[str], kp: float) -> str:
        """effort / velocity lines for a group with joints the URDF gives no limits (else nothing)."""
        lacking = sorted(unlimited & set(joint_names))
        if not lacking:
            return ""
        return (f"effort = {0.2 * kp:.4g}               # [N m] for {len(lacking)} joint(s) the URDF gives no limits\n"
                f"velocity = 10.0              # [rad/s] likewise (check them: {', '.join(lacking[:4])}"
                f"{', ...' if len(lacking) > 4 else ''})\n")

    no_gait = (f"# No [gait]: step period, swing and body height and foot spacing come from the leg length\n"
               f"# ({leg_length:.3f} m); `gaitref make` says which. Add a [gait] table to set them.\n")

    def spec_text(nominal: dict[str, float], kp_leg: float, fall: float, standing: float | None,
                  gait: str = "") -> str:
        nominal = {**inside, **nominal}
        frames = "\n".join(
            f"[frames.{sole_names[s]}]        # the lowest collision point of the foot, mid-bottom\n"
            f'parent = "{feet[s]}"\nxyz = [{soles[s][0]:.4f}, {soles[s][1]:.4f}, {soles[s][2]:.4f}]\n'
            + (f"rpy = [{', '.join(f'{x:.6f}' for x in sole_rpy[s])}]   # turned so that the sole's x points "
               "forward\n" if max(abs(x) for x in sole_rpy[s]) > 1e-6 else "")
            + (f"contact_box = [{', '.join(f'{x:.4f}' for x in boxes[s])}]   # [m] the URDF gives the foot no "
               "collision geometry: the scene adds this box, its bottom on the sole\n" if s in boxes else "")
            for s in ("left", "right"))
        nominal_lines = "\n".join(f"{k} = {v:.4f}" for k, v in nominal.items()) or "# (all joints at zero)"
        group_other = (f'\n[[actuators]]                   # everything else: half the legs\' stiffness\n'
                       f'joints = {_toml_list(others)}\nkp = {kp_leg / 2:.4g}\nkd = {kd_ratio * kp_leg / 2:.4g}\n'
                       f'armature = {ARMATURE_STEP_S ** 2 * kp_leg / 2:.3g}\n'
                       + limits(others, kp_leg / 2) if others else "")
        stand = f"standing is about {standing:.3f} m" if standing else "standing height unknown"
        why = ("the URDF's base x axis points backwards" if not any(up_rpy) else
               "the URDF's z axis is not up" + (" and its x axis points backwards" if flipped else ""))
        turned = (f"\nbase_rpy = [{', '.join(repr(round(x, 12)) for x in base_rpy)}]   # {why}"
                  if any(abs(x) > 1e-12 for x in base_rpy) else "")
        return f'''# gaitref robot spec for {name}, written by `gaitref robot init` from {urdf_path.name}.
# Check every line against the robot, then run `gaitref robot check` on this file.
# Lengths [m], angles [rad], gains [N m/rad] and [N m s/rad].
name = "{name}"
urdf = "{urdf_ref}"
base_link = "{base}"               # the URDF's root link{turned}
fall_height = {fall:.4f}           # [m] base height below which the robot has fallen ({stand})

[feet]
left = "{sole_names['left']}"
right = "{sole_names['right']}"

{frames}
[legs]                             # the moving joints from the base to each foot, hip first
left = {_toml_list(legs["left"])}
right = {_toml_list(legs["right"])}

[imitation]
joints = "legs"

[nominal]                # feet flat under the hips, hips {CROUCH * 100:.0f} % of the leg length below straight
{nominal_lines}

# Open loop the n pitch joints of a leg act in series against gravity: 2 kp / n >= m g h, doubled
# for margin (total mass {mass:.2f} kg, centre of mass {com_z:.3f} m above the feet).
[[actuators]]
joints = {_toml_list(sorted(leg_set))}
kp = {kp_leg:.4g}
kd = {kd_ratio * kp_leg:.4g}                  # chosen by a standing test (see robot init's notes)
armature = {ARMATURE_STEP_S ** 2 * kp_leg:.3g}       # [kg m^2] kp x (5 ms)^2: stable PD at the physics step
{limits(leg_set, kp_leg)}{group_other}
{gait or no_gait}'''

    mass = float(sum(model.inertias[i].mass for i in range(model.njoints)))
    pin.centerOfMass(model, data, q0)
    com_z = float(data.com[0][2] - min(bottom.values()))
    n_pitch = 3
    kp_leg = float(n_pitch * mass * 9.81 * com_z)  # 2 x (n m g h / 2)
    kd_ratio = KD_TIME * float(np.sqrt(com_z / 9.81))
    nominal, standing = _nominal_by_ik(spec_text, legs, kp_leg, leg_length, notes, spec_dir)
    fall = FALL_FRACTION * (standing if standing else leg_length)
    # damping: the first of kp / 50 (light, MOS-like), the pendulum-time rule, and kp / 12 with which the
    # standing test stands (heavy robots need more; some light-limbed ones fall with too much)
    for ratio in (0.02, kd_ratio, 1.0 / 12):
        kd_ratio = ratio
        if _stands(spec_text(nominal, kp_leg, fall, standing), spec_dir):
            notes.append(f"kd = kp x {ratio:.3g}: the first damping of kp / 50, kp x 0.13 sqrt(h / g) and kp / 12 "
                         "with which the nominal posture stands (3 s standing test)")
            break
    else:
        kd_ratio = KD_TIME * float(np.sqrt(com_z / 9.81))
        notes.append("the nominal posture did not stand with any of the damping values tried: run `gaitref robot "
                     "check` and tune [[actuators]]")
    gait = _searched_gait(spec_text(nominal, kp_leg, fall, standing), spec_dir, notes)
    return spec_text(nominal, kp_leg, fall, standing, gait), notes


def _searched_gait(text: str, spec_dir: Path, notes: list[str]) -> str:
    """The ``[gait]`` table :func:`gaitref.onboarding.gait_search.search_gait` finds for the draft ``text``
    (empty when none works, with the limit that prevents it in ``notes``)."""
    from gaitref.onboarding.gait_search import gait_table, search_gait

    try:
        search = search_gait(_draft_robot(text, spec_dir))
    except RobotSpecError as e:
        notes.append(f"no gait searched: {e}")
        return ""
    if search.gait is None:
        notes.append(f"{search.how}; the spec has no [gait] (the geometric default, which `robot check` tests)")
        return ""
    notes.append(f"[gait]: {search.how}")
    return gait_table(search)


#: A foot without any geometry gets a contact box of these fractions of the leg length (a G1 or MOS foot's).
FOOT_BOX_PER_LEG = (0.30, 0.13, 0.04)


def _contact_box(urdf: Any, urdf_path: Path, foot: str, T: Any, leg_length_m: float, model: Any,
                 data: Any) -> tuple[float, np.ndarray, tuple[float, float, float], str]:
    """A contact box for ``foot`` (world pose ``T``, all joints at zero, Pinocchio's ``model`` and ``data``
    posed so), which has no collision geometry: the world bounding box of the visual geometry of it and
    the links fixed to it (meshes read with trimesh), or, without one, a box of
    :data:`FOOT_BOX_PER_LEG` x the leg length with its top at the link's origin. Returns the sole's world
    height [m], its xy [m], the box's sizes [m] and how it was sized."""
    world = []
    for link in _fixed_group(urdf, foot):  # the foot and the links fixed to it (a sole, an IMU link)
        points = _visual_points(urdf, urdf_path, link)
        if points is not None and model.existFrame(link):
            L = data.oMf[model.getFrameId(link)]
            world.append(points @ L.rotation.T + L.translation)
    if world:
        world = np.concatenate(world)
        lo, hi = world.min(axis=0), world.max(axis=0)
        size = hi - lo
        if np.all(size > 1e-3):
            return float(lo[2]), (lo[:2] + hi[:2]) / 2, (float(size[0]), float(size[1]), float(min(size[2], 0.05))), \
                "the bounding box of its visual geometry"
    size = tuple(float(f * leg_length_m) for f in FOOT_BOX_PER_LEG)
    return float(T.translation[2] - size[2]), T.translation[:2].copy(), size, \
        f"no visual geometry either: {', '.join(f'{f:g}' for f in FOOT_BOX_PER_LEG)} x the leg length, below the link"


def _fixed_group(urdf: Any, link: str) -> list[str]:
    """``link`` and every link joined to it by fixed joints only (up and down the tree)."""
    edges: dict[str, list[str]] = {}
    for j in urdf.joints:
        if j.type == "fixed":
            edges.setdefault(j.parent, []).append(j.child)
            edges.setdefault(j.child, []).append(j.parent)
    group, todo = [link], [link]
    while todo:
        for other in edges.get(todo.pop(), []):
            if other not in group:
                group.append(other)
                todo.append(other)
    return group


def _visual_points(urdf: Any, urdf_path: Path, link_name: str) -> np.ndarray | None:
    """Vertices [m] of ``link_name``'s visual geometry in the link's frame (boxes' corners, meshes' vertices
    read with trimesh), or None when it has none that can be read."""
    import trimesh

    from gaitref.simulation.urdf_import import resolve_mesh

    link = next((lk for lk in urdf.links if lk.name == link_name), None)
    out = []
    for v in link.visuals if link is not None else []:
        T = v.origin if v.origin is not None else np.eye(4)
        geom, pts = v.geometry, None
        if geom is not None and geom.box is not None:
            half = np.asarray(geom.box.size, dtype=float) / 2
            pts = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half
        elif geom is not None and geom.mesh is not None:
            path = resolve_mesh(geom.mesh.filename, urdf_path)
            try:
                scale = 1.0 if geom.mesh.scale is None else np.asarray(geom.mesh.scale, dtype=float)
                pts = np.asarray(trimesh.load(str(path), force="mesh").vertices) * scale
            except Exception:  # noqa: BLE001 - a file trimesh cannot read (or none): no points from it
                pts = None
        if pts is not None and len(pts):
            out.append(pts @ T[:3, :3].T + T[:3, 3])
    return np.concatenate(out) if out else None


def _urdf_reference(urdf_path: Path, spec_dir: Path) -> str:
    """How the spec names its URDF: ``example-robot-data:<path>`` for the installed package's (so that the
    spec works wherever the package is installed), else relative to the spec's folder, else absolute."""
    from gaitref.robot import ERD_PREFIX, example_robot_data_dir

    for folder, prefix in ((spec_dir, ""), (example_robot_data_dir(), ERD_PREFIX)):
        try:
            return prefix + str(urdf_path.relative_to(folder.resolve()))
        except (ValueError, RobotSpecError):
            continue
    return str(urdf_path)


def _with_absolute_urdf(text: str, spec_dir: Path) -> str:
    """``text`` with its ``urdf = ...`` line made absolute (for a draft written elsewhere)."""
    line = next(x for x in text.splitlines() if x.startswith("urdf = "))
    urdf = line.split('"')[1]
    absolute = urdf if Path(urdf).is_absolute() or urdf.startswith("example-robot-data:") else str(
        (spec_dir / urdf).resolve())
    return text.replace(line, f'urdf = "{absolute}"')


def _draft_robot(text: str, spec_dir: Path) -> Any:
    """The :class:`gaitref.robot.Robot` of spec ``text`` (a draft; its URDF path resolved from ``spec_dir``)."""
    from gaitref.robot import Robot, load_robot_spec

    with tempfile.TemporaryDirectory() as tmp:
        draft = Path(tmp) / "draft.toml"
        draft.write_text(_with_absolute_urdf(text, spec_dir))
        return Robot(load_robot_spec(draft))


def _stands(text: str, spec_dir: Path) -> bool:
    from gaitref.onboarding.standing import standing_test

    try:
        return standing_test(_draft_robot(text, spec_dir)).stands
    except RobotSpecError:
        return False


def _crouch_guess(robot: Any, q_straight: np.ndarray, knee_rad: float = 0.3) -> np.ndarray:
    """A first guess of a crouch for IK: each leg's knee (its middle pitch joint, the joints whose axis is
    the lateral y axis standing) bent ``knee_rad`` the way its limits allow, the hip and ankle pitch
    turned by half of it the other way (in world terms) so that the foot stays flat under the hip;
    legs with fewer than three pitch joints bend their middle joint only. Clipped to the limits."""
    import pinocchio as pin

    pin.computeJointJacobians(robot.model, robot.data, q_straight)
    guess = np.zeros(robot.nj)
    for idx, names in zip(robot.leg_index, (robot.spec.left_leg, robot.spec.right_leg), strict=True):
        axis_y = []
        for name in names:
            jid = robot.model.getJointId(name)
            J = pin.getJointJacobian(robot.model, robot.data, jid, pin.ReferenceFrame.WORLD)
            axis = J[3:, robot.model.joints[jid].idx_v]
            axis_y.append(float(axis[1]) if abs(axis[1]) > 0.9 * np.linalg.norm(axis) else 0.0)
        pitch = [k for k, a in enumerate(axis_y) if a != 0.0]
        knee = pitch[len(pitch) // 2] if len(pitch) >= 3 else len(idx) // 2
        j = idx[knee]
        guess[j] = knee_rad if robot.q_max[j] >= -robot.q_min[j] else -knee_rad
        if len(pitch) >= 3 and axis_y[knee]:
            turn = axis_y[knee] * guess[j] / 2  # the knee's bend in world terms, halved
            for k in (pitch[0], pitch[-1]):
                guess[idx[k]] = -turn / axis_y[k]
    return np.clip(guess, robot.q_min, robot.q_max)


def _nominal_by_ik(spec_text, legs: dict[str, list[str]], kp_leg: float, leg_length: float,  # noqa: ANN001
                   notes: list[str], spec_dir: Path) -> tuple[dict[str, float], float | None]:
    """Crouched posture with the soles flat under the hips, by the reference IK."""
    from gaitref.authoring.ik import IKSettings, solve_path
    from gaitref.authoring.keyframes import TaskPath

    robot = _draft_robot(spec_text({}, kp_leg, 0.1, None), spec_dir)
    q_straight = robot.standing_configuration()
    soles, _ = robot.sole_poses(q_straight)
    robot.q_nominal = _crouch_guess(robot, q_straight)
    height = float(q_straight[2]) - CROUCH * leg_length
    path = TaskPath(time=np.zeros(1), base_pos=np.array([[0.0, 0.0, height]]), base_yaw=np.zeros(1),
                    base_lin_vel=np.zeros((1, 3)), base_ang_vel=np.zeros((1, 3)),
                    foot_pos=np.array([[[soles[0, 0], soles[0, 1], 0.0], [soles[1, 0], soles[1, 1], 0.0]]]),
                    foot_yaw=np.zeros((1, 2)), contact=np.ones((1, 2), dtype=bool), phase=np.zeros(1))
    try:
        q = solve_path(robot, path, IKSettings(max_iterations=200)).q[0]
    except Exception as e:  # noqa: BLE001 - IKError or a singular leg: fall back to straight legs
        notes.append(f"IK found no crouched posture ({e}); the nominal posture is all zeros: set [nominal] by hand")
        return {}, float(q_straight[2])
    leg_joints = legs["left"] + legs["right"]
    index = {n: i for i, n in enumerate(robot.joint_names)}
    nominal = {n: float(q[index[n]]) for n in leg_joints if abs(q[index[n]]) > 1e-4}
    return nominal, height
