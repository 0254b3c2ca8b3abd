"""Weighting strategies for imitation vs performance (the paper's Eqs. 2 and 6).

r_t = (1 - w_t^P) r_t^I + w_t^P r_t^P + w^R r_t^R + w^O r_t^O, with w^R = w^O = 1.

- ``ada`` (AdaMimic, Eq. 6): with both rewards normalised by R* (0 <= r <= R*),
  w^P = r^P / R* if r^I <= r^P, else min((4 r^I / R* - 3 r^P / R*)^2, 1.5).
- ``dm<w>`` / ``dm:<w>`` (DeepMimic-style fixed weight): w^P = w, e.g. ``dm0.2``, ``dm0.5``, ``dm0.8``.
- ``ni`` (no imitation): w^P = 1.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from gaitref.errors import GaitrefError

ADA_CAP = 1.5
STRATEGIES_HELP = "ada, dm0.2, dm0.5, dm0.8, ni, or dm:<w> with 0 <= w <= 1"


def adamimic_weight(r_imitation: np.ndarray, r_performance: np.ndarray, r_star: float) -> np.ndarray:
    """Eq. 6: the AdaMimic performance weight w^P for each (r^I, r^P) pair, elementwise.

    Args:
        r_imitation: imitation rewards r^I, in [0, R*].
        r_performance: performance rewards r^P, in [0, R*].
        r_star: the common upper bound R* (> 0), here 1 dt.
    """
    ri = np.asarray(r_imitation, dtype=float) / r_star
    rp = np.asarray(r_performance, dtype=float) / r_star
    return np.where(ri <= rp, rp, np.minimum((4.0 * ri - 3.0 * rp) ** 2, ADA_CAP))


@dataclass(frozen=True)
class Weighting:
    """A named strategy: ``adaptive`` (Eq. 6) or a fixed performance weight ``fixed``."""

    name: str
    adaptive: bool
    fixed: float = 0.0

    def performance_weight(self, r_imitation: np.ndarray, r_performance: np.ndarray, r_star: float) -> np.ndarray:
        """w^P per environment for this step."""
        if self.adaptive:
            return adamimic_weight(r_imitation, r_performance, r_star)
        return np.full(np.shape(r_performance), self.fixed)


def parse_weighting(name: str) -> Weighting:
    """``ada``, ``dm0.2``, ``dm:0.35``, ``ni`` -> a :class:`Weighting`; anything else is an error."""
    s = name.strip().lower()
    if s == "ada":
        return Weighting("ada", adaptive=True)
    if s == "ni":
        return Weighting("ni", adaptive=False, fixed=1.0)
    m = re.fullmatch(r"dm:?([0-9]*\.?[0-9]+)", s)
    if m:
        w = float(m.group(1))
        if 0.0 <= w <= 1.0:
            return Weighting(f"dm{w:g}", adaptive=False, fixed=w)
    raise GaitrefError(f"unknown weighting {name!r}: use {STRATEGIES_HELP}")
