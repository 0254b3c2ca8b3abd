"""Which checkpoint a command-box run hands over: the one that tracks a held-out schedule best
(``TrainConfig.select = "schedule"``, ``gaitref train --select schedule``).

A command-box run's tracking peaks before its end and then drifts (issue 26, ``docs/results/2026-12-24-widebox/``:
a map of 59 of 75 commands within the bounds at 8.6 M samples, 44 at the run's end 13.7 M). Its newest
checkpoint is then not its best policy. :func:`select_checkpoint` scores the run's later checkpoints on the
run's default 60 s schedule (:func:`rl.evaluation.box.default_schedule`: ten commands of its box, deterministic,
16 robots) and picks the best by :func:`schedule_score`. The schedule is held out from the map
(:func:`rl.evaluation.box.command_grid`) that the box's targets are judged on: on the issue's box none of the
schedule's ten commands is one of the map's 75, so a choice by the schedule is not a choice by the figure reported.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from gaitref.errors import GaitrefError
from gaitref.robot import Robot
from rl.evaluation.box import ScheduleReport, TrackingCriterion

_CRITERION = TrackingCriterion()
#: The share of training (by iteration) whose checkpoints :func:`select_checkpoint` considers: its later half.
LATER_FRACTION = 0.5


def schedule_score(rep: ScheduleReport, criterion: TrackingCriterion = _CRITERION) -> float:
    """The schedule's mean |vx error| and |wz error| in units of the criterion's bounds, summed (lower is better;
    1 + 1 is a policy at both bounds); ``inf`` when a robot fell."""
    if rep.falls:
        return math.inf
    return rep.mean_abs_error[0] / criterion.vx_error + rep.mean_abs_error[2] / criterion.wz_error


@dataclass(frozen=True)
class CandidateScore:
    """One checkpoint's result on the schedule: iteration, :func:`schedule_score`, mean |error| (vx, vy, wz), falls."""

    iteration: int
    score: float
    mean_abs_error: tuple[float, float, float]
    falls: int

    def line(self) -> str:
        """One line for the user (``gaitref train --select schedule`` and ``bench/bench_box.py --select``)."""
        return (f"checkpoint {self.iteration}: score {self.score:.2f}, mean |err| vx {self.mean_abs_error[0]:.3f} "
                f"m/s, wz {self.mean_abs_error[2]:.3f} rad/s, falls {self.falls}")


@dataclass(frozen=True)
class Selection:
    """The checkpoint chosen (``iteration``, ``path``) and every candidate's score, oldest first."""

    iteration: int
    path: Path
    candidates: tuple[CandidateScore, ...] = field(default_factory=tuple)

    def to_dict(self) -> dict[str, Any]:
        return {"iteration": self.iteration, "checkpoint": self.path.name, "criterion": asdict(_CRITERION),
                "score": "mean |vx err| / vx_error + mean |wz err| / wz_error over the run's default schedule; "
                         "inf with a fall",
                "candidates": [{**asdict(c), "score": c.score if math.isfinite(c.score) else None}
                               for c in self.candidates]}


def candidate_checkpoints(found: list[tuple[int, Path]], later_fraction: float = LATER_FRACTION
                          ) -> list[tuple[int, Path]]:
    """The checkpoints ``found`` (iteration, path) of the run's later ``later_fraction`` by iteration, oldest
    first (the newest always among them)."""
    if not found:
        raise GaitrefError("the run has no checkpoint to choose from")
    newest = max(it for it, _ in found)
    return sorted((it, p) for it, p in found if it >= (1.0 - later_fraction) * newest)


def select_checkpoint(robot: Robot, lib: Any, run: Path, *, envs: int = 16,
                      later_fraction: float = LATER_FRACTION,
                      on_candidate: Any = None) -> Selection:
    """The checkpoint of command-box run ``run`` (its gait library ``lib``) with the lowest
    :func:`schedule_score` on the run's default schedule, among its later checkpoints
    (:func:`candidate_checkpoints`); ties go to the newer. ``on_candidate(CandidateScore)`` hears each result."""
    from rl.evaluation.policy import evaluate_box
    from rl.runs.folder import checkpoints

    found = candidate_checkpoints(checkpoints(Path(run)), later_fraction)
    scores = []
    for it, path in found:
        rep, _ = evaluate_box(robot, lib, run, envs=envs, checkpoint=path)
        e = rep.mean_abs_error
        scores.append(CandidateScore(iteration=it, score=schedule_score(rep), mean_abs_error=(e[0], e[1], e[2]),
                                     falls=rep.falls))
        if on_candidate is not None:
            on_candidate(scores[-1])
    k = min(range(len(scores)), key=lambda i: (scores[i].score, -scores[i].iteration))
    return Selection(iteration=scores[k].iteration, path=found[k][1], candidates=tuple(scores))
