"""A curriculum on the command: from the reference's own velocity to the target, a step at a time.

With one reference, the policy normally sees the target command from the first iteration. When the
target is far from what the reference walks (the paper's task 2.3: a backward reference, a forward
target) the velocity reward (an RBF, Table 3) pays almost nothing for any motion the policy
explores, so there is no gradient toward the target. The curriculum (``EnvConfig.target_curriculum``,
opt-in) commands the training environments a point on the straight line from the reference's
(vx, vy, wz) to the target's, and moves it one ``increment`` of the way further after every
iteration whose robots tracked the current command by the walking criterion's tolerances
(:class:`gaitref.walking.WalkCriterion`, on the iteration's per-step mean velocity), in the
components the curriculum moves (those where the target differs from the start; the others are
the walking evaluation's business). The periodic walking evaluation always commands the target itself.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from gaitref.errors import ConfigError
from gaitref.walking import WalkCriterion

#: Fraction of the way from the reference's velocity to the target per tracked iteration.
DEFAULT_INCREMENT = 0.05


@dataclass(frozen=True)
class TargetCurriculum:
    """Commands on the line from ``start`` (the reference's velocity) to ``target``.

    Attributes:
        start: (vx [m/s], vy [m/s], wz [rad/s]) the curriculum begins at.
        target: (vx [m/s], vy [m/s], wz [rad/s]) it ends at.
        increment: fraction of the way added per tracked iteration, in (0, 1].
    """

    start: tuple[float, float, float]
    target: tuple[float, float, float]
    increment: float = DEFAULT_INCREMENT

    def __post_init__(self) -> None:
        if not 0.0 < self.increment <= 1.0:
            raise ConfigError(f"curriculum increment must be in (0, 1] (got {self.increment!r})")

    def command(self, progress: float) -> np.ndarray:
        """The (3,) command at ``progress`` in [0, 1] (0: ``start``, 1: ``target``)."""
        p = float(np.clip(progress, 0.0, 1.0))
        start = np.asarray(self.start, dtype=float)
        return start + p * (np.asarray(self.target, dtype=float) - start)

    def tracks(self, achieved: Sequence[float], progress: float, criterion: WalkCriterion | None = None) -> bool:
        """Whether ``achieved`` (vx, vy, wz) is within the walking criterion's tolerances of the command at
        ``progress`` in every component the curriculum moves."""
        c = criterion or WalkCriterion()
        cmd = self.command(progress)
        tol = (c.velocity_tol(cmd[0]), c.velocity_tol(cmd[1]), c.yaw_rate_tol)
        moved = [i for i in range(3) if self.start[i] != self.target[i]]
        return all(abs(float(achieved[i]) - cmd[i]) <= tol[i] for i in moved)

    def advance(self, progress: float, achieved: Sequence[float], criterion: WalkCriterion | None = None) -> float:
        """The progress after an iteration that achieved ``achieved``: one increment further if it tracked."""
        step = self.increment if self.tracks(achieved, progress, criterion) else 0.0
        return min(1.0, float(progress) + step)
