"""Which checkpoint a command-box run hands over: the one that tracks a held-out schedule best
(``TrainConfig.select = "schedule"``, ``gaitref train --select schedule``), the one that falls least from starts
drawn across the box and then tracks best (``"box"``), or the one that falls least, then misses the gain band least,
then tracks best (``"gains"``).

A command-box run's tracking peaks before its end and then drifts (issue 26, ``docs/results/2026-12-24-widebox/``:
a map of 59 of 75 commands within the bounds at 8.6 M samples, 44 at the run's end 13.7 M). Its newest
checkpoint is then not its best policy. :func:`select_checkpoint` scores the run's later checkpoints on the
run's default 60 s schedule (:func:`rl.evaluation.box.default_schedule`: ten commands of its box, deterministic,
16 robots) and picks the best by :func:`schedule_score`. The schedule is held out from the map
(:func:`rl.evaluation.box.command_grid`) that the box's targets are judged on: on the issue's box none of the
schedule's ten commands is one of the map's 75, so a choice by the schedule is not a choice by the figure reported.

The schedule's 16 robots all start on one command and rarely fall, while the box's "no fall" is judged over 300
starts at 75 commands, where a policy falling once in a few hundred starts reads 0-2 by chance (issue 26,
``docs/results/2026-12-24-corners/``: over 2400 starts, ada_s1's checkpoint 850 fell at 0.04 % of them and its
exported 937 at 1.08 %, both with no schedule fall). ``"box"`` adds :class:`StartsProbe`: robots held at commands
drawn across the box (and the library's reachable box), from start states of their own seeds, scored by
:func:`rank_key`: fewest robots fallen (schedule and starts), then the least tracking error over both. Each axis of
a probe command is on one of the box's bounds with probability ``edge_share`` (either bound alike), else uniform
between them: the falls are on the box's faces (25 of ada_s1's 26 at |vy| = 0.15, the other at vx = -0.3),
which commands drawn uniformly seldom reach (checkpoint 937: none of 800 such starts fell). About one probe
command in eight is a corner of the box (a command of the map too); the rest lie off the map's grid, and the
probe's seeds (1000 on) are not those of ``bench/box_fall_rate.py`` (0 .. N-1), so the map and the fall rate stay
held out.

``"box"``'s tracking error is a mean |error|: it does not tell a policy that undershoots every command (a gain of
0.85) from one that scatters around them, and issue 26's target is a gain band (vx and yaw gains within
:data:`GAIN_BAND`, 0.9-1.1). ``docs/results/2026-12-25-edges/``: ``--select box`` exported fall-free checkpoints
whose gains were 0.85-0.90. ``"gains"`` reads the probe's own gains (:attr:`StartsResult.vx_gain`, its commands
with |v*| >= 0.2, as the map's) and ranks by :func:`gains_rank_key`: fewest falls, then the least
:func:`gain_shortfall` (how far the probe's gains lie outside the band), then the tracking error, then the newer.

With ``average`` = K >= 2 (``gaitref train --select-average K``) the candidates are also the averages of every K
consecutive later checkpoints (:mod:`rl.runs.average`), ranked with the checkpoints by the same key: the
selection, not the user, decides whether an average is handed over.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gaitref.errors import GaitrefError
from gaitref.robot import Robot
from rl.evaluation.box import MapReport, ScheduleReport, TrackingCriterion, velocity_gains

_CRITERION = TrackingCriterion()
#: The share of training (by iteration) whose checkpoints :func:`select_checkpoint` considers: its later half.
LATER_FRACTION = 0.5
#: Issue 26's command-box gain band: achieved / commanded vx and yaw rate within it.
GAIN_BAND = (0.9, 1.1)


def tracking_error(mean_abs_error: Any, criterion: TrackingCriterion = _CRITERION) -> float:
    """|vx error| / the vx bound + |wz error| / the wz bound (``mean_abs_error``: (vx, vy, wz) [m/s, rad/s])."""
    return float(mean_abs_error[0] / criterion.vx_error + mean_abs_error[2] / criterion.wz_error)


def schedule_score(rep: ScheduleReport, criterion: TrackingCriterion = _CRITERION) -> float:
    """The schedule's mean |vx error| and |wz error| in units of the criterion's bounds, summed (lower is better;
    1 + 1 is a policy at both bounds); ``inf`` when a robot fell."""
    if rep.falls:
        return math.inf
    return tracking_error(rep.mean_abs_error, criterion)


@dataclass(frozen=True)
class StartsProbe:
    """``--select box``'s starts: ``commands`` commands drawn inside the run's box and the library's reachable box
    (seed ``seed``; each axis on a bound with probability ``edge_share``, else uniform: :func:`probe_commands`),
    ``robots_per_command`` robots each, held ``seconds`` [s] from the reference state
    at phases drawn with seeds ``seed``, ``seed + 1``, ... (``draws`` of them). 100 x 4 x 2 = 800 starts, about
    20 s per checkpoint on this project's 2-core machine (27 s with the schedule)."""

    commands: int = 100
    robots_per_command: int = 4
    draws: int = 2
    seconds: float = 6.0
    seed: int = 1000
    edge_share: float = 0.5

    def __post_init__(self) -> None:
        if min(self.commands, self.robots_per_command, self.draws) < 1 or not self.seconds > 0:
            raise GaitrefError(f"a starts probe needs at least one command, robot and draw and seconds > 0: {self}")
        if not 0.0 <= self.edge_share <= 1.0:
            raise GaitrefError(f"a starts probe's edge_share is a probability in [0, 1] (got {self.edge_share})")

    @property
    def starts(self) -> int:
        return self.commands * self.robots_per_command * self.draws


def probe_commands(box: tuple[tuple[float, float], ...], reachable_box: dict[str, tuple[float, float]] | None,
                   probe: StartsProbe) -> np.ndarray:
    """``(probe.commands, 3)`` commands (vx [m/s], vy [m/s], wz [rad/s]) drawn inside ``box`` (per axis (lo, hi))
    intersected with ``reachable_box`` (``GaitLibrary.reachable_box()``, ``None``: the box alone): each axis on its
    lower or upper bound with probability ``probe.edge_share / 2`` each, else uniform between them."""
    lo, hi = np.array([b[0] for b in box], dtype=float), np.array([b[1] for b in box], dtype=float)
    if reachable_box is not None:
        lo = np.maximum(lo, [reachable_box[a][0] for a in ("vx", "vy", "wz")])
        hi = np.minimum(hi, [reachable_box[a][1] for a in ("vx", "vy", "wz")])
    if np.any(hi < lo):
        raise GaitrefError(f"the box {box} and the library's reachable box {reachable_box} do not overlap")
    rng = np.random.default_rng(probe.seed)
    u = rng.uniform(0.0, 1.0, size=(probe.commands, 3))
    edge = rng.uniform(0.0, 1.0, size=(probe.commands, 3)) < probe.edge_share
    u[edge] = rng.integers(0, 2, size=int(edge.sum()))
    return lo + u * (hi - lo)


@dataclass(frozen=True)
class StartsResult:
    """A checkpoint on :class:`StartsProbe`: robots fallen of ``starts``, the mean over the probe's commands
    (of those with a robot left up) of :func:`tracking_error` of their achieved velocity, and the probe's vx and
    yaw gains (:func:`rl.evaluation.box.velocity_gains` over its commands and draws with |v*| >= 0.2; ``nan``: no
    such command, or a result written before the gains were read)."""

    falls: int
    starts: int
    tracking_error: float
    vx_gain: float = math.nan
    wz_gain: float = math.nan


def starts_result(reports: list[MapReport], criterion: TrackingCriterion = _CRITERION) -> StartsResult:
    """The :class:`StartsResult` of a probe's maps (one per draw)."""
    falls = sum(int(np.sum(r.falls)) for r in reports)
    starts = sum(len(r.falls) * r.robots_per_point for r in reports)
    err = np.concatenate([np.array(r.abs_error, dtype=float) for r in reports])
    ok = np.isfinite(err[:, 0]) & np.isfinite(err[:, 2])
    track = float(np.mean([tracking_error(e, criterion) for e in err[ok]])) if ok.any() else math.inf
    cmd = np.concatenate([np.array(r.commands, dtype=float) for r in reports])
    ach = np.concatenate([np.array(r.achieved, dtype=float) for r in reports])
    (gx, _), (gw, _) = velocity_gains(cmd, ach, np.ones(len(cmd), dtype=bool))
    return StartsResult(falls=falls, starts=starts, tracking_error=track, vx_gain=gx, wz_gain=gw)


def gain_shortfall(vx_gain: float, wz_gain: float, band: tuple[float, float] = GAIN_BAND) -> float:
    """How far the gains lie outside ``band`` (lo, hi), summed over vx and yaw: 0 when both are within it. An
    unknown gain (``nan``: no command to judge it on) adds nothing."""
    lo, hi = band
    return float(sum(max(0.0, lo - g) + max(0.0, g - hi) for g in (vx_gain, wz_gain) if math.isfinite(g)))


@dataclass(frozen=True)
class CandidateScore:
    """One candidate's result: iteration, :func:`schedule_score`, the schedule's mean |error| (vx, vy, wz) and
    falls and, with ``--select box``, its :class:`StartsResult` (``starts``). A candidate is a checkpoint or, with
    ``average`` > 1, the average of consecutive ones (``averaged``: their iterations, oldest first;
    ``iteration`` the newest: :mod:`rl.runs.average`); ``checkpoint`` is its file's name in ``checkpoints/``."""

    iteration: int
    score: float
    mean_abs_error: tuple[float, float, float]
    falls: int
    starts: StartsResult | None = None
    checkpoint: str = ""
    averaged: tuple[int, ...] = ()

    @property
    def name(self) -> str:
        """``checkpoint N`` or ``average of A-B (k checkpoints)``."""
        if self.averaged:
            return f"average of {self.averaged[0]}-{self.averaged[-1]} ({len(self.averaged)} checkpoints)"
        return f"checkpoint {self.iteration}"

    def line(self) -> str:
        """One line for the user (``gaitref train --select`` and ``bench/bench_box.py --select``)."""
        line = (f"{self.name}: score {self.score:.2f}, mean |err| vx {self.mean_abs_error[0]:.3f} "
                f"m/s, wz {self.mean_abs_error[2]:.3f} rad/s, falls {self.falls}")
        if self.starts is not None:
            line += (f"; starts across the box: {self.starts.falls} of {self.starts.starts} fell, tracking error "
                     f"{self.starts.tracking_error:.2f}")
            if math.isfinite(self.starts.vx_gain) or math.isfinite(self.starts.wz_gain):
                line += f", gains vx {self.starts.vx_gain:.3f} wz {self.starts.wz_gain:.3f}"
        return line


def rank_key(c: CandidateScore) -> tuple[float, ...]:
    """Sort key of a candidate, lowest best. Without a starts probe: (:func:`schedule_score`, -iteration).
    With one: (robots fallen on the schedule and the starts, the schedule's :func:`tracking_error` + the starts',
    -iteration): the fewest falls, then the best tracking, then the newer. Last, a single checkpoint before an
    average ending at it."""
    if c.starts is None:
        return (c.score, -c.iteration, len(c.averaged))
    return (c.falls + c.starts.falls, tracking_error(c.mean_abs_error) + c.starts.tracking_error, -c.iteration,
            len(c.averaged))


def gains_rank_key(c: CandidateScore) -> tuple[float, ...]:
    """``--select gains``' sort key, lowest best: (robots fallen on the schedule and the starts, the starts'
    :func:`gain_shortfall`, the schedule's + the starts' :func:`tracking_error`, -iteration); without a starts
    probe, :func:`rank_key`'s."""
    if c.starts is None:
        return rank_key(c)
    return (c.falls + c.starts.falls, gain_shortfall(c.starts.vx_gain, c.starts.wz_gain),
            tracking_error(c.mean_abs_error) + c.starts.tracking_error, -c.iteration, len(c.averaged))


#: Each probing selection mode's sort key and how ``selection.json`` words it.
RANKS = {
    "box": (rank_key, "fewest robots fallen on the schedule and the starts, then the least schedule + starts "
                      "tracking error (each |vx err| / vx_error + |wz err| / wz_error), then the newer"),
    "gains": (gains_rank_key, "fewest robots fallen on the schedule and the starts, then the least shortfall of the "
                              f"starts' vx and yaw gains outside {GAIN_BAND[0]:g}-{GAIN_BAND[1]:g}, then the least "
                              "schedule + starts tracking error, then the newer"),
}


@dataclass(frozen=True)
class Selection:
    """The candidate chosen (``iteration``, ``path``) and every candidate's score (the checkpoints oldest first, then
    the averages)."""

    iteration: int
    path: Path
    candidates: tuple[CandidateScore, ...] = field(default_factory=tuple)
    mode: str = "schedule"
    probe: StartsProbe | None = None

    @property
    def chosen(self) -> CandidateScore | None:
        """The chosen candidate's score (the candidate whose file is ``path``; ``None`` if none is)."""
        return next((c for c in self.candidates if c.checkpoint == self.path.name), None)

    @property
    def averaged(self) -> tuple[int, ...]:
        """The iterations the chosen candidate averages; empty for a single checkpoint."""
        return self.chosen.averaged if self.chosen is not None else ()

    def to_dict(self) -> dict[str, Any]:
        d = {"iteration": self.iteration, "checkpoint": self.path.name, "averaged": list(self.averaged),
             "mode": self.mode,
             "criterion": asdict(_CRITERION),
             "score": "mean |vx err| / vx_error + mean |wz err| / wz_error over the run's default schedule; "
                      "inf with a fall",
             "candidates": [{**asdict(c), "score": c.score if math.isfinite(c.score) else None}
                            for c in self.candidates]}
        if self.probe is not None:
            d["probe"] = asdict(self.probe)
            d["rank"] = RANKS[self.mode][1]
        return d


def candidate_checkpoints(found: list[tuple[int, Path]], later_fraction: float = LATER_FRACTION
                          ) -> list[tuple[int, Path]]:
    """The checkpoints ``found`` (iteration, path) of the run's later ``later_fraction`` by iteration, oldest
    first (the newest always among them)."""
    if not found:
        raise GaitrefError("the run has no checkpoint to choose from")
    newest = max(it for it, _ in found)
    return sorted((it, p) for it, p in found if it >= (1.0 - later_fraction) * newest)


def average_windows(found: list[tuple[int, Path]], average: int) -> list[list[tuple[int, Path]]]:
    """Every run of ``average`` consecutive checkpoints of ``found`` (oldest first), oldest window first; none for
    ``average`` < 2 or fewer checkpoints."""
    if average < 2:
        return []
    return [found[i - average + 1:i + 1] for i in range(average - 1, len(found))]


def select_checkpoint(robot: Robot, lib: Any, run: Path, *, envs: int = 16,
                      later_fraction: float = LATER_FRACTION, mode: str = "schedule",
                      probe: StartsProbe | None = None, average: int = 1, on_candidate: Any = None) -> Selection:
    """The candidate of command-box run ``run`` (its gait library ``lib``) that :func:`rank_key` ranks first among
    its later checkpoints (:func:`candidate_checkpoints`) and, with ``average`` >= 2, the averages of every
    ``average`` consecutive ones among them (:func:`average_windows`, each written as
    ``checkpoints/average_<first>-<last>.pt``: :func:`rl.runs.average.average_checkpoints`): ``mode``
    ``"schedule"``, the lowest :func:`schedule_score` on the run's default schedule; ``"box"``, also
    :class:`StartsProbe` ``probe`` (default: its defaults) across the run's box; ``"gains"``, the same probe ranked
    by :func:`gains_rank_key`. Ties go to the newer, then to a single checkpoint.
    ``on_candidate(CandidateScore)`` hears each result."""
    from rl.config import SELECTIONS
    from rl.evaluation.policy import evaluate_box
    from rl.runs.average import average_checkpoints, average_name
    from rl.runs.folder import checkpoints

    if mode not in SELECTIONS or mode == "last":
        raise GaitrefError(f"a selection is by 'schedule', 'box' or 'gains' (got {mode!r})")
    probe = (probe or StartsProbe()) if mode in RANKS else None
    found = candidate_checkpoints(checkpoints(Path(run)), later_fraction)
    todo: list[tuple[int, Path, tuple[int, ...]]] = [(it, path, ()) for it, path in found]
    for window in average_windows(found, average):
        first, last = window[0][0], window[-1][0]
        out = average_checkpoints([p for _, p in window], Path(run) / "checkpoints" / average_name(first, last))
        todo.append((last, out, tuple(it for it, _ in window)))
    on_starts = _starts_evaluator(robot, lib, run, probe) if probe is not None else None
    scores = []
    for it, path, averaged in todo:
        rep, _ = evaluate_box(robot, lib, run, envs=envs, checkpoint=path)
        e = rep.mean_abs_error
        scores.append(CandidateScore(iteration=it, score=schedule_score(rep), mean_abs_error=(e[0], e[1], e[2]),
                                     falls=rep.falls, starts=on_starts(path) if on_starts is not None else None,
                                     checkpoint=path.name, averaged=averaged))
        if on_candidate is not None:
            on_candidate(scores[-1])
    key = RANKS[mode][0] if mode in RANKS else rank_key
    k = min(range(len(scores)), key=lambda i: key(scores[i]))
    return Selection(iteration=scores[k].iteration, path=todo[k][1], candidates=tuple(scores), mode=mode,
                     probe=probe)


def _starts_evaluator(robot: Robot, lib: Any, run: Path, probe: StartsProbe) -> Any:
    """A function of a checkpoint's path giving its :class:`StartsResult` on ``probe`` (one environment for all)."""
    from rl.evaluation.box import evaluate_map
    from rl.evaluation.policy import evaluation_env, load_policy
    from rl.runs.folder import run_command_box

    commands = probe_commands(run_command_box(run), lib.reachable_box(), probe)
    env, _, cfg = evaluation_env(robot, lib, run, len(commands) * probe.robots_per_command, probe.seconds)

    def evaluate(path: Path) -> StartsResult:
        policy = load_policy(run, env, cfg, path)
        return starts_result([evaluate_map(env, policy, commands, seconds=probe.seconds, seed=probe.seed + d)
                              for d in range(probe.draws)])

    return evaluate
