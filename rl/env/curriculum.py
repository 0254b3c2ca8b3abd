"""A curriculum on the command: from the reference's own velocity to the target, a step at a time.

With one reference, the policy normally sees the target command from the first iteration. When the
target is far from what the reference walks (the paper's task 2.3: a backward reference, a forward
target) the velocity reward (an RBF, Table 3) pays almost nothing for any motion the policy
explores, so there is no gradient toward the target. The curriculum (``EnvConfig.target_curriculum``,
opt-in) commands the training environments a point on the straight line from the reference's
(vx, vy, wz) to the target's, and moves it one ``increment`` of the way further after every
iteration whose robots kept up with the current command (on the iteration's per-step mean
velocity), in the components the curriculum moves (those where the target differs from the start;
the others are the walking evaluation's business). Keeping up means: within ``lead`` of the
command (m/s for vx, vy; rad/s for wz), or, with ``lead`` 0, within the walking criterion's
tolerances (:class:`gaitref.criterion.WalkCriterion`: 0.05 m/s at low speeds). A lead near the
velocity kernel's steepest slope (sigma / sqrt(2) = 0.28 m/s for Table 3's sigma^2 0.16) keeps the
command where a little more speed pays the most: on task 2.3 it reversed the gait in half the
samples, but the policies stepped at two to three times the reference's rhythm (docs/training.md), so
the default stays the tolerances. ``max_falls`` (``--curriculum-max-falls``) holds the command while more than
that share of an iteration's finished episodes end in a fall, so that robots still learning to stand (whose
velocity is that of falling) do not move it. The periodic walking evaluation always commands the target itself.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from gaitref.criterion import WalkCriterion
from gaitref.errors import ConfigError
from gaitref.validate import number_problem

#: Fraction of the way from the reference's velocity to the target per tracked iteration.
DEFAULT_INCREMENT = 0.05
#: Largest lead of the command over the achieved velocity [m/s, rad/s].
MAX_LEAD = 2.0


@dataclass(frozen=True)
class TargetCurriculum:
    """Commands on the line from ``start`` (the reference's velocity) to ``target``.

    Attributes:
        start: (vx [m/s], vy [m/s], wz [rad/s]) the curriculum begins at.
        target: (vx [m/s], vy [m/s], wz [rad/s]) it ends at.
        increment: fraction of the way added per tracked iteration, in (0, 1].
        lead: how far [m/s, rad/s] the command may run ahead of the achieved velocity and still
            advance; 0: the walking criterion's tolerances.
        max_falls: the largest share of the iteration's finished episodes that may end in a fall for the
            command to advance, in [0, 1]; 1: no such condition (robots still learning to stand may move it).
    """

    start: tuple[float, float, float]
    target: tuple[float, float, float]
    increment: float = DEFAULT_INCREMENT
    lead: float = 0.0
    max_falls: float = 1.0

    def __post_init__(self) -> None:
        problem = (number_problem("curriculum increment", self.increment, 0.0, 1.0, lo_open=True)
                   or number_problem("curriculum lead", self.lead, 0.0, MAX_LEAD, why="m/s, rad/s")
                   or number_problem("curriculum max_falls", self.max_falls, 0.0, 1.0))
        if problem:
            raise ConfigError(problem)

    def command(self, progress: float) -> np.ndarray:
        """The (3,) command at ``progress`` in [0, 1] (0: ``start``, 1: ``target``)."""
        p = float(np.clip(progress, 0.0, 1.0))
        start = np.asarray(self.start, dtype=float)
        return start + p * (np.asarray(self.target, dtype=float) - start)

    def tracks(self, achieved: Sequence[float], progress: float, criterion: WalkCriterion | None = None) -> bool:
        """Whether ``achieved`` (vx, vy, wz) is within ``lead`` (or, with ``lead`` 0, the walking criterion's
        tolerances) of the command at ``progress`` in every component the curriculum moves."""
        cmd = self.command(progress)
        if self.lead > 0.0:
            tol = (self.lead,) * 3
        else:
            c = criterion or WalkCriterion()
            tol = (c.velocity_tol(cmd[0]), c.velocity_tol(cmd[1]), c.yaw_rate_tol(cmd[2]))
        moved = [i for i in range(3) if self.start[i] != self.target[i]]
        return all(abs(float(achieved[i]) - cmd[i]) <= tol[i] for i in moved)

    def advance(self, progress: float, achieved: Sequence[float], criterion: WalkCriterion | None = None,
                fall_fraction: float = 0.0) -> float:
        """The progress after an iteration that achieved ``achieved``, ``fall_fraction`` of its finished episodes
        ending in a fall: one increment further if it tracked and no more than ``max_falls`` of them fell."""
        up = fall_fraction <= self.max_falls
        step = self.increment if up and self.tracks(achieved, progress, criterion) else 0.0
        return min(1.0, float(progress) + step)
