"""The running mean of a per-step quantity over each environment's last gait cycle.

The walking criterion judges a policy's *mean* velocity (``gaitref.criterion``: |vx - vx*|, |vy - vy*|
<= 0.05 m/s, |wz - wz*| <= 0.1 rad/s), while Table 3's tracking terms score the *instantaneous*
one. Within a step a biped's base sways sideways and turns by several times those tolerances, so a
constant drift of 0.07 m/s sideways or 0.1 rad/s of turn costs a per-step kernel almost nothing
(``docs/results/2026-12-20-drift``). :class:`CycleMean` keeps the last ``window`` samples of each
environment (one gait cycle: the sway averages out, the drift stays) for the ``*_cycle`` reward terms of
:mod:`rl.rewards.terms`.
"""

from __future__ import annotations

import numpy as np

__all__ = ["CycleMean"]


class CycleMean:
    """Mean of the last ``window`` samples (N, dim) of each of N environments; fewer after a :meth:`clear`.

    :meth:`mean_with` gives the mean the window would have with one more sample, without storing it (the
    reward of the step that sample ends); :meth:`push` stores it.
    """

    def __init__(self, n_envs: int, window: int, dim: int) -> None:
        if window < 1:
            raise ValueError(f"window must be >= 1 sample (got {window})")
        self.window = int(window)
        self._buf = np.zeros((self.window, n_envs, dim))
        self._sum = np.zeros((n_envs, dim))
        self._count = np.zeros(n_envs, dtype=np.int64)
        self._head = np.zeros(n_envs, dtype=np.int64)  # the slot the next sample goes to (the oldest when full)
        self._all = np.arange(n_envs)

    def _oldest_if_full(self) -> np.ndarray:
        full = (self._count == self.window)[:, None]
        return np.where(full, self._buf[self._head, self._all], 0.0)

    def mean_with(self, x: np.ndarray) -> np.ndarray:
        """(N, dim): the mean of the window with ``x`` (N, dim) added (its oldest sample dropped when full)."""
        n = np.minimum(self._count + 1, self.window)[:, None]
        return (self._sum - self._oldest_if_full() + x) / n

    def push(self, x: np.ndarray) -> None:
        """Store ``x`` (N, dim), one sample per environment."""
        self._sum += x - self._oldest_if_full()
        self._buf[self._head, self._all] = x
        self._head = (self._head + 1) % self.window
        self._count = np.minimum(self._count + 1, self.window)

    def clear(self, ids: np.ndarray) -> None:
        """Forget every sample of environments ``ids`` (a new episode)."""
        self._sum[ids] = 0.0
        self._count[ids] = 0
        self._head[ids] = 0
