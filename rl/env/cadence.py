"""The rhythm of the reference a policy imitates: the reference's own (the paper, and every preset), or
quickened for a target faster than the reference (``gaitref train --retime``: a reference gaitref re-makes,
more developed than the one the user gave).

A casual reference made for one speed fixes its rhythm too, and a residual policy that follows the
reference's phase keeps that rhythm: to reach a faster target it can only lengthen its steps. MOS's
0.4 m/s reference steps at 3.33 Hz with 0.12 m steps; 0.6 m/s at that rate needs 0.18 m steps, beyond
what the legs reach at the default gait (about 0.165 m: ``gaitref make`` reaches vx 0.55 m/s). People
walking faster raise both their cadence and their step length, each by about the square root of the
speed ratio. So with ``cadence = "target"`` the environment imitates the reference re-made
(:func:`gaitref.authoring.reference.retimed`: the same steps, a shorter step period) with its step frequency
raised by ``sqrt(v* / v_ref)``, at most :data:`MAX_CADENCE_RATIO` (inside the walking criterion's
+-30 % rhythm window, which still measures against the reference the user gave). Measured in
``docs/training.md`` and ``docs/results/2026-12-17-adamimic/`` (task 1.2).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from gaitref.authoring.gait import GaitParams
from gaitref.authoring.reference import Reference, retimed
from gaitref.robot import Robot

#: ``"reference"``: imitate the reference at its own rhythm (the paper); ``"target"``: quicken it for
#: a faster target (:func:`cadence_ratio`).
CADENCES = ("reference", "target")

#: Largest step-frequency ratio the retiming applies (the walking criterion allows +-30 %).
MAX_CADENCE_RATIO = 1.25


def cadence_ratio(gait: GaitParams, target: Sequence[float]) -> float:
    """Step-frequency ratio for walking at ``target`` (vx [m/s], vy [m/s], wz [rad/s]) from a reference
    of ``gait``: ``sqrt(v_along / v_ref)``, with v_ref the reference's planar speed and v_along the
    target's planar velocity along the reference's direction, clipped to [1, MAX_CADENCE_RATIO].
    1 when the reference stands still or the target is not faster in the reference's direction
    (slower targets, a reversed direction, a turn on the spot)."""
    v_ref = math.hypot(gait.vx, gait.vy)
    if v_ref < 1e-6:
        return 1.0
    along = (float(target[0]) * gait.vx + float(target[1]) * gait.vy) / v_ref
    if along <= v_ref:
        return 1.0
    return min(math.sqrt(along / v_ref), MAX_CADENCE_RATIO)


def retimed_step_period(gait: GaitParams, ratio: float) -> float:
    """The step period [s] nearest ``gait.step_period / ratio`` that samples the cycle exactly (a
    multiple of ``gait.dt / 2``), never longer than ``gait.step_period``."""
    quantum = gait.dt / 2
    n = min(round(gait.step_period / ratio / quantum), round(gait.step_period / quantum))
    return max(n, 1) * quantum


def reference_for_target(robot: Robot, ref: Reference, target: Sequence[float], cadence: str) -> Reference:
    """The reference the environment imitates for ``target`` under ``cadence`` (one of :data:`CADENCES`):
    ``ref`` itself, or ``ref`` re-made at the step period of :func:`cadence_ratio`."""
    if cadence not in CADENCES:
        raise ValueError(f"cadence must be one of {', '.join(CADENCES)} (got {cadence!r})")
    if cadence == "reference":
        return ref
    gait = ref.gait
    period = retimed_step_period(gait, cadence_ratio(gait, target))
    if abs(period - gait.step_period) < 1e-9:
        return ref
    return retimed(robot, ref, period)
