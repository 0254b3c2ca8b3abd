"""Command sampling that leans toward the box's commands the policy does not yet track
(``EnvConfig.command_sampling = "focus"``, issue 26).

Uniform sampling gives every part of the command box the same share of the samples, however well the policy
already tracks it. On the issue's box (vx -0.3 to 0.5 m/s) the backward commands that decide the vx gain are an
eighth of the draws, and the box runs' maps miss there while they hit almost everything between -0.1 and 0.3
(``docs/results/2026-12-24-reach/``). Under ``focus`` the box is split into :data:`CELLS` equal cells (one along
an axis the box fixes) and each command *segment* (the time an environment holds one command) is scored when it
ends: it tracked when the robot did not fall and the errors of its mean vx and wz after :data:`SETTLE_S` are
within :data:`VX_BOUND` and :data:`WZ_BOUND` (the map's bounds, :class:`rl.evaluation.box.TrackingCriterion`).
Each cell keeps a running share of tracked segments ``s`` (an exponential mean with weight :data:`EMA` on the
newest, 0 before its first), and a new command falls in cell ``c`` with probability

    p_c  proportional to  1 + focus * (1 - s_c)

and uniformly inside it: uniform while nothing is tracked and once everything is, and a cell that never tracks
drawn ``1 + focus`` times as often as one that always does. The tilt is bounded on purpose: a cell no policy can
track (a command beyond what the robot can do) takes at most that multiple of its uniform share.
"""

from __future__ import annotations

import numpy as np

#: Cells per axis (vx, vy, wz) of the box; an axis the box fixes has one.
CELLS = (8, 3, 5)
#: Seconds after a new command that its segment's score leaves out (the robot changing gait).
SETTLE_S = 1.0
#: The map's bounds (rl.evaluation.box.TrackingCriterion's vx_error [m/s] and wz_error [rad/s]).
VX_BOUND, WZ_BOUND = 0.08, 0.20
#: Weight of the newest segment in a cell's running share of tracked segments.
EMA = 0.1


class TrackingFocus:
    """The cells of a box, their running shares of tracked segments, and sampling by them (module docstring).

    ``lo``, ``hi``: (3,) the box's bounds per axis vx [m/s], vy [m/s], wz [rad/s]; ``focus`` >= 0: the extra
    weight of a cell that never tracks.
    """

    def __init__(self, lo: np.ndarray, hi: np.ndarray, *, focus: float, cells: tuple[int, int, int] = CELLS) -> None:
        self.lo, self.hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
        self.cells = tuple(c if b > a else 1 for c, a, b in zip(cells, self.lo, self.hi, strict=True))
        self.focus = float(focus)
        #: Running share of tracked segments per cell (flat, C order over vx, vy, wz).
        self.tracked = np.zeros(int(np.prod(self.cells)))
        #: Segments scored per cell.
        self.segments = np.zeros(len(self.tracked), dtype=np.int64)

    def cell_of(self, commands: np.ndarray) -> np.ndarray:
        """``(n,)`` flat cell index of ``(n, 3)`` commands (commands on or beyond an edge go to the edge's cell)."""
        span = np.where(self.hi > self.lo, self.hi - self.lo, 1.0)
        n = np.array(self.cells)
        k = np.clip(np.floor((np.asarray(commands) - self.lo) / span * n).astype(int), 0, n - 1)
        return np.ravel_multi_index(k.T, self.cells)

    def record(self, commands: np.ndarray, tracked: np.ndarray) -> None:
        """Score ended segments: ``(n, 3)`` their commands, ``(n,)`` bool whether each tracked."""
        for c, t in zip(self.cell_of(commands), np.asarray(tracked, dtype=float), strict=True):
            self.tracked[c] += EMA * (t - self.tracked[c])
            self.segments[c] += 1

    def probabilities(self) -> np.ndarray:
        """``(cells,)`` the probability of each cell for the next command."""
        w = 1.0 + self.focus * (1.0 - self.tracked)
        return w / w.sum()

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``(n, 3)`` commands: a cell by :meth:`probabilities`, then uniformly inside it."""
        cell = rng.choice(len(self.tracked), size=n, p=self.probabilities())
        k = np.array(np.unravel_index(cell, self.cells)).T  # (n, 3)
        width = (self.hi - self.lo) / np.array(self.cells)
        return self.lo + (k + rng.random((n, 3))) * width

    def state(self) -> dict[str, list[float] | list[int]]:
        """The running shares and segment counts per cell, to store in a checkpoint (plain lists)."""
        return {"cells": list(self.cells), "tracked": self.tracked.tolist(), "segments": self.segments.tolist()}

    def load_state(self, state: dict) -> None:
        """Continue from :meth:`state`'s dict; ValueError when it is for other cells or malformed."""
        try:
            cells = tuple(int(c) for c in state["cells"])
            tracked = np.asarray(state["tracked"], dtype=float)
            segments = np.asarray(state["segments"], dtype=np.int64)
        except (KeyError, TypeError, ValueError) as e:
            raise ValueError(f"not a command-focus state ({e.__class__.__name__})") from e
        if cells != self.cells or tracked.shape != self.tracked.shape or segments.shape != self.segments.shape:
            raise ValueError(f"a command-focus state for cells {cells}, not this box's {self.cells}")
        if not (np.all(np.isfinite(tracked)) and np.all((tracked >= 0) & (tracked <= 1)) and np.all(segments >= 0)):
            raise ValueError("a command-focus state with shares outside [0, 1] or negative counts")
        self.tracked, self.segments = tracked.copy(), segments.copy()

    @property
    def mastery(self) -> float:
        """The mean over the cells of their running shares of tracked segments, in [0, 1]."""
        return float(self.tracked.mean())


def segment_tracked(fell: np.ndarray, error_sum: np.ndarray, scored_steps: np.ndarray) -> np.ndarray:
    """``(n,)`` whether each ended segment tracked: no fall, at least one scored step, and the |mean vx error| and
    |mean wz error| within the bounds (the error of the segment's mean velocity, as the map scores a command: a
    step's velocity sways about its mean through the gait cycle); ``error_sum`` ``(n, 2)`` the sums of the signed
    vx error [m/s] and wz error [rad/s] over its ``scored_steps`` ``(n,)``."""
    steps = np.maximum(scored_steps, 1)[:, None]
    mean = np.abs(error_sum / steps)
    return ~np.asarray(fell, dtype=bool) & (scored_steps > 0) & (mean[:, 0] <= VX_BOUND) & (mean[:, 1] <= WZ_BOUND)
