"""The timing of a control step against a reference, defined once for ``check`` and training.

A reference samples the walk at times ``i * dt`` (frame ``i``). Control step ``k`` starts at
time ``k * dt`` in the state of frame ``k``, holds one joint target for ``dt``, and ends at time
``(k + 1) * dt``. Open loop, the target held during step ``k`` is frame ``k``
(:func:`target_frame`); the state at the end of step ``k`` is compared with frame ``k + 1``
(:func:`compared_frame`), the reference at the same time. Training's imitation reward and
``check``'s tracking error both use :func:`compared_frame`.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np


def target_frame(step: int | np.ndarray) -> int | np.ndarray:
    """Reference frame whose joint positions are the open-loop target during control step ``step``."""
    return step


def compared_frame(step: int | np.ndarray) -> int | np.ndarray:
    """Reference frame the state at the *end* of control step ``step`` is compared with."""
    return step + 1


#: ``"reference"``: the phase advances one frame per control step (the paper, every preset); ``"learned"``: the
#: policy sets the rate with one more action (:func:`phase_rate`), within :data:`CLOCK_RATE_RANGE`;
#: ``"steered"``: the rate is a state the policy observes and changes with one more action (:func:`steered_rate`).
CLOCKS = ("reference", "learned", "steered")
#: The learned clock's rates, as multiples of the reference's (the walking criterion allows +-30 % of its rhythm).
CLOCK_RATE_RANGE = (0.75, 1.3)
#: Rate change per unit of the learned clock's action (an action of 0 is the reference's rate).
CLOCK_GAIN = 0.5
#: Rate change per second per unit of the steered clock's action [1/s]: from the reference's rate to its reverse
#: (1 to -1) in 0.8 s at an action of -1.
STEER_GAIN = 2.5
#: Each clock's gain when none is given.
CLOCK_GAINS = {"learned": CLOCK_GAIN, "steered": STEER_GAIN}
#: Where the steered clock's training episodes start (:func:`start_rates`): ``"range"``, anywhere in the rate
#: range; ``"toward"``, on the side of it whose played reference moves along the command.
CLOCK_STARTS = ("range", "toward")


def phase_rate(clock_action: np.ndarray | float, rate_range: tuple[float, float] = CLOCK_RATE_RANGE,
               gain: float = CLOCK_GAIN) -> np.ndarray:
    """Frames the learned clock advances in one control step: ``1 + gain * clock_action`` clipped to
    ``rate_range`` (multiples of the reference's one frame per step)."""
    return np.clip(1.0 + gain * np.asarray(clock_action, dtype=float), rate_range[0], rate_range[1])


def steered_rate(rate: np.ndarray | float, clock_action: np.ndarray | float, rate_range: tuple[float, float],
                 gain: float, control_dt_s: float) -> np.ndarray:
    """The steered clock's rate after one control step: ``rate + gain * control_dt_s * clock_action`` clipped to
    ``rate_range`` (multiples of the reference's one frame per step; ``gain`` in 1/s per unit of action)."""
    moved = np.asarray(rate, dtype=float) + gain * control_dt_s * np.asarray(clock_action, dtype=float)
    return np.clip(moved, rate_range[0], rate_range[1])


def next_clock_rate(kind: str, rate: np.ndarray | float, clock_action: np.ndarray | float,
                    rate_range: tuple[float, float], gain: float, control_dt_s: float) -> np.ndarray:
    """The rate of a ``"learned"`` (:func:`phase_rate`: set by the action) or ``"steered"`` clock
    (:func:`steered_rate`: moved from ``rate`` by the action) after one control step: training's and the
    controller's one rule."""
    if kind == "steered":
        return steered_rate(rate, clock_action, rate_range, gain, control_dt_s)
    return phase_rate(clock_action, rate_range, gain)


def start_bounds(rate_range: tuple[float, float], along: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """The lowest and highest start rate of the steered clock where the reference's planar velocity dotted with
    the command is ``along`` [m^2/s^2] (``(N,)`` or a number): positive, the range's part at rates >= 0 (the
    reference played forwards); negative, its part at rates <= 0 (played backwards in time: a backward walk
    becomes a forward one), or the whole range if it has no negative rates; 0, the whole range."""
    lo, hi = rate_range
    along = np.asarray(along, dtype=float)
    low = np.where(along > 0.0, max(lo, 0.0), lo)
    high = np.where((along < 0.0) & (lo < 0.0), min(hi, 0.0), hi)
    return low, high


def start_rates(rng: np.random.Generator, n: int, rate_range: tuple[float, float],
                along: np.ndarray | None = None) -> np.ndarray:
    """``n`` start rates of the steered clock, one per episode, drawn uniformly: from ``rate_range`` (``along``
    None), or from :func:`start_bounds` of each episode's ``along`` ``(n,)`` (the starts "toward" the command)."""
    low, high = start_bounds(rate_range, np.broadcast_to(0.0 if along is None else along, (n,)))
    return rng.uniform(low, high, size=n)


def _looped(frame_of: Callable[[np.ndarray], np.ndarray], phase: np.ndarray, frames: int,
            value_dims: int) -> np.ndarray:
    """``frame_of(whole frames)`` at ``phase`` (N,) of a cycle of ``frames`` frames whose values have ``value_dims``
    dimensions: looked up at whole frames (an integer array), interpolated linearly between the two frames of
    fractional ones (the last frame toward the first)."""
    phase = np.asarray(phase)
    if np.issubdtype(phase.dtype, np.integer):
        return frame_of(phase % frames)
    i0 = np.floor(phase).astype(np.int64)
    w = (phase - i0).reshape(-1, *([1] * value_dims))
    return (1.0 - w) * frame_of(i0 % frames) + w * frame_of((i0 + 1) % frames)


def at_phase(cycle: np.ndarray, phase: np.ndarray) -> np.ndarray:
    """The values of a looped cycle ``cycle`` ``(F, ...)`` at frames ``phase`` ``(N,)``: whole frames (an integer
    array) are looked up, fractional ones interpolated linearly between their two frames (the last frame
    interpolates toward the first)."""
    return _looped(lambda i: cycle[i], phase, len(cycle), cycle.ndim - 1)


def at_phase_each(cycles: np.ndarray, phase: np.ndarray) -> np.ndarray:
    """:func:`at_phase` with one cycle per row: ``cycles`` ``(N, F, ...)``, ``phase`` ``(N,)``."""
    rows = np.arange(len(cycles))
    return _looped(lambda i: cycles[rows, i], phase, cycles.shape[1], cycles.ndim - 2)
