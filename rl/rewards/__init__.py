"""Rewards: the terms and their scales (:mod:`.terms`, Table 3 and the default preset's) and the
imitation/performance weighting (:mod:`.weights`: AdaMimic's Eq. 6, fixed weights, none)."""
