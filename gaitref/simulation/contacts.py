"""Steps from foot contacts: touch-downs and swing clearance, shared by ``check`` and the walking evaluation."""

from __future__ import annotations

import numpy as np

#: A touch-down needs the foot off the floor for at least this many control samples (40 ms at 50 Hz).
AIRBORNE_SAMPLES = 2


def touchdowns_and_clearance(contact: np.ndarray, height: np.ndarray) -> tuple[np.ndarray, list[float]]:
    """Touch-downs per environment and the peak sole height of every completed swing.

    Args:
        contact: ``(T, N, 2)`` feet on the floor. height: ``(T, N, 2)`` sole heights [m].

    A touch-down is contact after at least :data:`AIRBORNE_SAMPLES` samples in the air; the
    swing before it contributes its highest sole height.
    """
    T, N, _ = contact.shape
    counts = np.zeros(N, dtype=int)
    peaks: list[float] = []
    for e in range(N):
        for f in range(2):
            air, peak = 0, 0.0
            for t in range(T):
                if contact[t, e, f]:
                    if air >= AIRBORNE_SAMPLES:
                        counts[e] += 1
                        peaks.append(peak)
                    air, peak = 0, 0.0
                else:
                    air += 1
                    peak = max(peak, float(height[t, e, f]))
    return counts, peaks
