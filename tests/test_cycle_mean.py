"""The gait-cycle running mean (rl.env.cycle_mean); its reward terms are tested in test_rewards, the
environment's use of it in test_env."""

from __future__ import annotations

import numpy as np
import pytest

from rl.env.cycle_mean import CycleMean


def test_the_mean_is_over_the_last_window_samples_and_restarts_after_a_clear():
    rng = np.random.default_rng(0)
    xs = rng.normal(size=(11, 2, 3))
    m = CycleMean(2, 4, 3)
    for k, x in enumerate(xs):
        # mean_with is the mean the window has once x is stored, and does not store it
        np.testing.assert_allclose(m.mean_with(x), xs[max(0, k - 3):k + 1].mean(axis=0), atol=1e-12)
        np.testing.assert_allclose(m.mean_with(x), m.mean_with(x))
        m.push(x)
    m.clear(np.array([1]))
    y = rng.normal(size=(2, 3))
    np.testing.assert_allclose(m.mean_with(y)[1], y[1])  # environment 1 starts over
    np.testing.assert_allclose(m.mean_with(y)[0], np.concatenate([xs[-3:, 0], y[None, 0]]).mean(axis=0))
    with pytest.raises(ValueError, match="window"):
        CycleMean(2, 0, 3)
