"""The paper's experiments (section "Experiments"), stated once: each task imitates a casual reference made
at ``reference_vx`` and is trained towards ``target``.

Task 1.x imitates the vx = 0.4 m/s reference (1.1: its own speed; 1.2: faster; 1.3: faster, sideways and
turning); task 2.x imitates a reference other than the target (2.2: a slower one, 0.15 m/s; 2.3: one walking
backwards at 0.4 m/s). Task 2.1 is task 1.2. ``examples/paper_grid.toml`` is the same grid as a sweep file
(a test holds the two together), ``bench/bench_learning.py`` trains them one by one.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class PaperTask:
    """One task: the reference's commanded vx [m/s] and the target (vx [m/s], vy [m/s], wz [rad/s])."""

    reference_vx: float
    target: tuple[float, float, float]


PAPER_TASKS: dict[str, PaperTask] = {
    "1.1": PaperTask(0.4, (0.4, 0.0, 0.0)),
    "1.2": PaperTask(0.4, (0.6, 0.0, 0.0)),
    "1.3": PaperTask(0.4, (0.5, 0.2, -1.0)),
    "2.2": PaperTask(0.15, (0.6, 0.0, 0.0)),
    "2.3": PaperTask(-0.4, (0.6, 0.0, 0.0)),
}
#: The tasks of the paper's two figures of learning curves.
FIGURES: dict[str, tuple[str, ...]] = {"1": ("1.1", "1.2", "1.3"), "2": ("1.2", "2.2", "2.3")}
#: No-imitation runs exist once per target: a task 2.x shows the NI run of the task 1.x with its target.
NI_OF: dict[str, str] = {"1.1": "1.1", "1.2": "1.2", "1.3": "1.3", "2.2": "1.2", "2.3": "1.2"}
