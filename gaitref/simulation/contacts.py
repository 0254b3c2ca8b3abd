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
    counts, _, peaks, _ = gait_events(contact, height, AIRBORNE_SAMPLES)
    return counts, peaks


def gait_events(contact: np.ndarray, height: np.ndarray, min_step_samples: int
                ) -> tuple[np.ndarray, np.ndarray, list[float], list[list[int]]]:
    """Steps and hops per environment, the swing peaks of the steps, and each environment's order of feet.

    Args:
        contact: ``(T, N, 2)`` feet on the floor (left, right). height: ``(T, N, 2)`` sole heights [m].
        min_step_samples: an air phase of at least this many samples ending in a touch-down is a step;
            a shorter one (but of at least :data:`AIRBORNE_SAMPLES`) is a hop (a stance foot lifted and
            put down again), which neither counts as a step nor changes the order of feet.

    Returns:
        steps ``(N,)``, hops ``(N,)``, the peak sole height of every step's swing, and per environment the
        foot (0 left, 1 right) of each step in time order.
    """
    T, N, _ = contact.shape
    steps, hops = np.zeros(N, dtype=int), np.zeros(N, dtype=int)
    peaks: list[float] = []
    order: list[list[int]] = []
    for e in range(N):
        events: list[tuple[int, int]] = []
        for f in range(2):
            air, peak = 0, 0.0
            for t in range(T):
                if contact[t, e, f]:
                    if air >= min_step_samples:
                        steps[e] += 1
                        peaks.append(peak)
                        events.append((t, f))
                    elif air >= AIRBORNE_SAMPLES:
                        hops[e] += 1
                    air, peak = 0, 0.0
                else:
                    air += 1
                    peak = max(peak, float(height[t, e, f]))
        order.append([f for _, f in sorted(events)])
    return steps, hops, peaks, order


def hops_now(contact: np.ndarray, air_samples: np.ndarray, min_step_samples: int) -> tuple[np.ndarray, np.ndarray]:
    """One control sample of :func:`gait_events`'s rule, for robots stepping now.

    Args:
        contact: ``(N, 2)`` feet on the floor after this sample. air_samples: ``(N, 2)`` samples each foot has
            been off the floor up to this one. min_step_samples: as in :func:`gait_events`.

    Returns:
        ``(N, 2)`` feet that touch down now after a hop's air phase (at least :data:`AIRBORNE_SAMPLES`, fewer
        than ``min_step_samples``), and the air counters after this sample.
    """
    hop = contact & (air_samples >= AIRBORNE_SAMPLES) & (air_samples < min_step_samples)
    return hop, np.where(contact, 0, air_samples + 1)
