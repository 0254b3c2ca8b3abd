"""Gait values a robot can walk with: the search behind the ``[gait]`` table of ``gaitref robot init``.

The geometric defaults (:func:`gaitref.robot.gait_from_geometry`, MOS's gait scaled by the leg length)
suit most humanoids but not all: a narrow ankle range (Romeo's ankle pitch, -0.52 to 0.79 rad) puts a
foot target of the default swing out of reach. :func:`search_gait` tries gait shapes in an order of
preference (the default first, then lower swings, other body heights, shorter steps, wider feet) and
keeps the first one that

- IK realises for two cycles of each :func:`probe_commands` (stepping in place, and a modest forward,
  sideways and turning walk) with every leg joint at least :data:`MARGIN_RAD` inside its limits, and
- stands, held by the servos for 3 s in physics in its first frame (both feet down at its body height).

When none does, the result names the joint limit that stopped most of the tried shapes.
"""

from __future__ import annotations

import itertools
import math
from collections import Counter
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gaitref.errors import GaitParamError, IKError

#: Each leg joint stays this far inside its limits over every probe [rad] (about 3 degrees).
MARGIN_RAD = 0.05

#: Probe commands, scaled to the robot: forward steps of 15 % of the leg length L per step, sideways
#: 10 %, and a turn of 0.15 rad per step.
FORWARD_STEP_PER_LEG = 0.15
SIDEWAYS_STEP_PER_LEG = 0.10
TURN_PER_STEP_RAD = 0.15

#: The shapes tried, as changes of the geometric default, in order of preference (outer loop first): the
#: swing height's factor (clearance matters most to a walk, so it is lowered last... but before the body
#: height moves far), the body height's change [fraction of L], the step period's factor, the foot spacing's.
SWING_FACTORS = (1.0, 0.75, 0.5, 0.35)
BODY_CHANGES = (0.0, 0.01, 0.02, -0.03, 0.03, -0.06, -0.10)
PERIOD_FACTORS = (1.0, 0.8)
SPACING_FACTORS = (1.0, 1.2)


@dataclass(frozen=True)
class GaitTrial:
    """One shape tried: its ``[gait]`` values, the smallest joint-limit margin over the probes [rad]
    (``-inf`` where IK failed), what bound it (e.g. ``"forward: LAnklePitch at its lower limit -0.524 rad"``)
    and whether its first frame stood (None: not tested)."""

    gait: dict[str, float]
    margin_rad: float
    binding: str
    limit: tuple[str, str, float] | None = None
    stands: bool | None = None


@dataclass(frozen=True)
class GaitSearch:
    """Result of :func:`search_gait`: the chosen ``gait`` (None when no shape worked), the probes, every
    trial, and a sentence on how the gait was found (or why none was)."""

    gait: dict[str, float] | None
    commands: dict[str, tuple[float, float, float]]
    trials: list[GaitTrial] = field(default_factory=list)
    how: str = ""


def probe_commands(robot: Any, step_period_s: float) -> dict[str, tuple[float, float, float]]:
    """The commands (vx [m/s], vy [m/s], wz [rad/s]) a searched gait must reach: stepping in place, and a
    modest forward, sideways and turning walk scaled to the leg length (legs without a third hip joint
    cannot turn on the spot: no turning probe for 5-joint legs)."""
    from gaitref.robot import leg_length

    L = leg_length(robot)
    out = {"in place": (0.0, 0.0, 0.0),
           "forward": (round(FORWARD_STEP_PER_LEG * L / step_period_s, 3), 0.0, 0.0),
           "sideways": (0.0, round(SIDEWAYS_STEP_PER_LEG * L / step_period_s, 3), 0.0)}
    if len(robot.spec.left_leg) >= 6:
        out["turning"] = (0.0, 0.0, round(TURN_PER_STEP_RAD / step_period_s, 3))
    return out


def candidate_shapes(default: dict[str, float], leg_length_m: float) -> list[dict[str, float]]:
    """The shapes :func:`search_gait` tries, the geometric ``default`` first (see the module docstring)."""
    out = []
    for swing, body, period, spacing in itertools.product(SWING_FACTORS, BODY_CHANGES, PERIOD_FACTORS,
                                                          SPACING_FACTORS):
        out.append({**default,
                    "swing_height": round(default["swing_height"] * swing, 4),
                    "body_height": round(default["body_height"] + body * leg_length_m, 4),
                    "step_period": round(default["step_period"] * period, 2),
                    "foot_spacing": round(default["foot_spacing"] * spacing, 4)})
    return out


def _trial(robot: Any, shape: dict[str, float], commands: dict[str, tuple[float, float, float]]) -> GaitTrial:
    """IK of two cycles of every probe command at ``shape``: the smallest margin to a leg joint's limit."""
    from gaitref.authoring.gait import GaitParams
    from gaitref.authoring.reference import _solve

    legs = robot.leg_index.ravel()
    worst, binding, limit = math.inf, "", None
    for name, (vx, vy, wz) in commands.items():
        try:
            _, _, sol = _solve(robot, GaitParams.for_robot(shape, vx=vx, vy=vy, wz=wz, cycles=2))
        except IKError as e:
            lim = e.limits[0] if e.limits else None
            why = f"{lim[0]} at its {lim[1]} limit {lim[2]:+.3f} rad" if lim else " ".join(str(e).split())
            return GaitTrial(shape, -math.inf, f"{name}: {why}", lim)
        except GaitParamError as e:
            return GaitTrial(shape, -math.inf, f"{name}: {e}")
        q = sol.q[:, legs]
        lo, hi = robot.q_min[legs], robot.q_max[legs]
        margins = np.minimum(q - lo, hi - q).min(axis=0)
        j = int(np.argmin(margins))
        if margins[j] < worst:
            side = "lower" if (q[:, j] - lo[j]).min() <= (hi[j] - q[:, j]).min() else "upper"
            value = float(lo[j] if side == "lower" else hi[j])
            worst, limit = float(margins[j]), (robot.joint_names[legs[j]], side, value)
            binding = f"{name}: {limit[0]} {worst:.3f} rad from its {side} limit {value:+.3f} rad"
    return GaitTrial(shape, worst, binding, limit)


def _first_frame_stands(robot: Any, shape: dict[str, float]) -> bool:
    """Does the robot stand for 3 s in the first frame of stepping in place at ``shape`` (both feet down)?"""
    import copy

    from gaitref.authoring.gait import GaitParams
    from gaitref.authoring.reference import _solve
    from gaitref.errors import GaitrefError
    from gaitref.onboarding.standing import standing_test

    _, _, sol = _solve(robot, GaitParams.for_robot(shape, cycles=2))
    posed = copy.copy(robot)
    posed.q_nominal = robot.q_nominal.copy()
    legs = robot.leg_index.ravel()
    posed.q_nominal[legs] = sol.q[0, legs]
    try:
        return standing_test(posed).stands
    except GaitrefError:
        return False


def search_gait(robot: Any, *, margin_rad: float = MARGIN_RAD) -> GaitSearch:
    """The first shape of :func:`candidate_shapes` that IK reaches with ``margin_rad`` on every probe and
    that stands (see the module docstring); ``gait`` None, with the reason in ``how``, when none does."""
    from gaitref.robot import gait_from_geometry, leg_length

    default = gait_from_geometry(robot)
    commands = probe_commands(robot, default["step_period"])
    trials: list[GaitTrial] = []
    shapes = candidate_shapes(default, leg_length(robot))
    for shape in shapes:
        probes = probe_commands(robot, shape["step_period"])
        t = _trial(robot, shape, probes)
        if t.margin_rad >= margin_rad:
            t = GaitTrial(t.gait, t.margin_rad, t.binding, t.limit, stands=_first_frame_stands(robot, shape))
        trials.append(t)
        if t.stands:
            changed = [k for k in shape if shape[k] != default[k]]
            what = ("the geometric default" if not changed else
                    "the geometric default with " + ", ".join(f"{k} {default[k]:g} -> {shape[k]:g}" for k in changed))
            probe = ", ".join(f"{n} ({', '.join(f'{x:g}' for x in c)})" for n, c in probes.items())
            how = (f"{what} (shape {len(trials)} of {len(shapes)} tried): IK reaches two "
                   f"cycles of {probe} [vx m/s, vy m/s, wz rad/s] with every leg joint >= {t.margin_rad:.3f} rad "
                   f"inside its limits (binding: {t.binding}), and its first frame stands for 3 s")
            return GaitSearch(shape, probes, trials, how)
    return GaitSearch(None, commands, trials, _why_none(trials, margin_rad))


def _why_none(trials: list[GaitTrial], margin_rad: float) -> str:
    """Which joint limit stopped most of the trials."""
    limits = Counter(t.limit for t in trials if t.limit is not None and not t.stands)
    fell = sum(t.stands is False for t in trials)
    parts = []
    if limits:
        (joint, side, value), n = limits.most_common(1)[0]
        parts.append(f"{joint}'s {side} limit ({value:+.3f} rad) stopped {n} of {len(trials)} shapes (IK out of "
                     f"reach or within {margin_rad:.2f} rad of it)")
    if fell:
        parts.append(f"{fell} shape(s) IK reached did not stand for 3 s")
    return "no gait shape works: " + ("; ".join(parts) or "IK reached none of them")


def gait_table(search: GaitSearch) -> str:
    """The ``[gait]`` TOML table of a successful search, with a comment saying how it was found."""
    assert search.gait is not None
    lines = [f"# {line}" for line in _wrap(f"Found by `gaitref robot init`: {search.how}.")]
    lines.append("[gait]")
    units = {"step_period": "[s]", "double_support": "[fraction of a step]", "swing_height": "[m]",
             "body_height": "[m]", "foot_spacing": "[m]"}
    lines += [f"{k} = {f'{v:.4g}':<10} # {units.get(k, '')}" for k, v in search.gait.items()]
    return "\n".join(lines) + "\n"


def _wrap(text: str, width: int = 108) -> list[str]:
    import textwrap

    return textwrap.wrap(text, width)
