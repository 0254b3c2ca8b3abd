"""The timing of a control step against a reference, defined once for ``check`` and training.

A reference samples the walk at times ``i * dt`` (frame ``i``). Control step ``k`` starts at
time ``k * dt`` in the state of frame ``k``, holds one joint target for ``dt``, and ends at time
``(k + 1) * dt``. Open loop, the target held during step ``k`` is frame ``k``
(:func:`target_frame`); the state at the end of step ``k`` is compared with frame ``k + 1``
(:func:`compared_frame`), the reference at the same time. Training's imitation reward and
``check``'s tracking error both use :func:`compared_frame`.
"""

from __future__ import annotations

import numpy as np


def target_frame(step: int | np.ndarray) -> int | np.ndarray:
    """Reference frame whose joint positions are the open-loop target during control step ``step``."""
    return step


def compared_frame(step: int | np.ndarray) -> int | np.ndarray:
    """Reference frame the state at the *end* of control step ``step`` is compared with."""
    return step + 1
