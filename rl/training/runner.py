"""rsl-rl-lib's ``OnPolicyRunner`` for a :class:`rl.env.mimic.MimicEnv` and a :class:`rl.config.TrainConfig`."""

from __future__ import annotations

import contextlib
import io

from rl.config import TrainConfig
from rl.env.mimic import MimicEnv


def make_runner(env: MimicEnv, cfg: TrainConfig):
    from rsl_rl.runners import OnPolicyRunner

    with contextlib.redirect_stdout(io.StringIO()):  # the runner prints its networks
        return OnPolicyRunner(env, cfg.rsl_rl_dict(), log_dir=None, device="cpu")
