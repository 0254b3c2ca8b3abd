"""The residual's anchor under the adaptive weight (``EnvConfig.action_offset = "adaptive"``, issue 26).

The default preset's actions are residuals on the reference's joint positions: a zero action walks the
reference. That prior is outside Eq. 6's reach: when the adaptive weight discourages imitation (w^P > 1, a
negative imitation weight 1 - w^P in Eq. 2), the reference still holds the policy through its anchor. Under
the ``adaptive`` anchor a zero action means

    q_anchor = q_nominal + s (q_ref(phase) - q_nominal),   s in [0, 1] (the anchor's reference share),

and Eq. 6 moves ``s``: after each iteration, by the iteration's samples over :attr:`AnchorFade.samples`
times (share of steps with w^P < 1) - (share of steps with w^P > 1). While Eq. 6 encourages imitation
the anchor stays on (or returns to) the reference; while it discourages imitation the anchor slides to the
nominal posture, the paper's own action space, and the policy carries the reference's pattern only as far as
the rewards pay for it. ``s`` starts at 1 (the default preset's residual); it is part of the run's state
(``progress.csv`` column ``anchor_share``) and of ``policy.json`` (a controller computes the same anchor).
"""

from __future__ import annotations

from dataclasses import dataclass

#: Samples of wholly discouraged imitation that move the anchor from the reference to the nominal posture.
DEFAULT_FADE_SAMPLES = 2_000_000.0


@dataclass(frozen=True)
class AnchorFade:
    """How Eq. 6 moves the anchor's reference share.

    Attributes:
        samples: environment steps, all with w^P > 1, that take the share from 1 to 0 (> 0;
            ``EnvConfig.anchor_fade_samples``).
    """

    samples: float = DEFAULT_FADE_SAMPLES

    def advance(self, share: float, encouraged: float, discouraged: float, samples: int) -> float:
        """The share after an iteration of ``samples`` environment steps, ``encouraged`` of them with w^P < 1
        and ``discouraged`` with w^P > 1 (fractions in [0, 1])."""
        moved = share + samples / self.samples * (encouraged - discouraged)
        return min(1.0, max(0.0, moved))
