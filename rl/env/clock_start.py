"""Where a steered clock starts when nobody draws it at random: the rate its critic values most (issue 26).

Under ``EnvConfig.clock = "steered"`` training episodes start at rates drawn from the whole
``clock_rate_range``, so that the policy meets the reference played at every rate, backwards in time too
(or, with ``clock_starts = "toward"``, from the part of it whose played reference moves along the command).
A policy may then keep more than one gait, each with its own basin of start rates: on MOS task 2.3 (a backward
reference, a forward target; seed 1, ``docs/results/2026-12-21-steered/``) the starts below about -0.5 settle at
-1.06 and walk forward, those above at +0.87 and walk backwards like the reference. An evaluation or a
robot must start somewhere; starting at the reference's rate, 1, would judge only the basin that the
reference's own direction falls in. :func:`critic_start_rate` lets training choose instead: the rate whose
start states (the reference's state at a few phases, its velocities scaled by the rate, as at training's
resets) the critic gives the highest mean value, the return the policy expects from there. The training loop
sets it before each evaluation and records it (``progress.csv`` column ``clock_start_rate``, ``policy.json``'s
``clock.start_rate``); evaluations and players start there.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import torch

from gaitref.simulation.timing import start_bounds

#: Phases of the cycle (evenly spaced) each candidate rate's value is averaged over.
START_PHASES = 4


def critic_start_rate(env: Any, critic: Callable[[Any], torch.Tensor], phases: int = START_PHASES) -> float:
    """The start rate [multiples of the reference's] in ``env.cfg.clock_rate_range`` (with ``clock_starts =
    "toward"``, in the part of it training starts at, for the first robot's command) with the highest mean
    critic value over ``phases`` evenly spaced phases of the cycle; one candidate per robot of ``env`` (a
    steered-clock :class:`rl.env.mimic.MimicEnv`, whose robots this resets). ``critic`` maps the observation
    (a TensorDict) to values ``(N, 1)``."""
    n = env.num_envs
    lo, hi = env.cfg.clock_rate_range
    if env.cfg.clock_starts == "toward":  # only the rates training starts at: the critic knows nothing of the others
        low, high = start_bounds((lo, hi), env.reference_along_command(np.arange(1)))
        lo, hi = float(low[0]), float(high[0])
    rates = np.linspace(lo, hi, n) if n > 1 else np.array([env.clock_start_rate])
    ids = np.arange(n)
    values = np.zeros(n)
    with torch.no_grad():
        for k in range(phases):
            env.reset_envs(ids, phases=np.full(n, (k * env.fpc) // phases), rates=rates)
            values += critic(env.get_observations()).reshape(n).cpu().numpy().astype(float)
    return float(rates[int(np.argmax(values))])
