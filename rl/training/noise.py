"""The exploration noise's ceiling: a schedule that lowers the Gaussian policy's action std during training.

PPO learns the std of its action noise with the mean. Where noise helps the sampled returns, the std stays up or
grows, and the mean is optimised *for a noisy robot*: a G1 policy of 2026-12-20 walks 0.36 m/s with its
training noise (std 0.27 rad on every joint target) and 0.26 m/s without it, which is how the deterministic
policy, the one that is evaluated and deployed, is run (``bench/noise_gap.py``,
``docs/results/2026-12-20-noise/``). The ceiling makes the noise fall, so that the mean has to produce the gait
itself:

    ceiling(s) = init_std                                   for s <= start
               = init_std * (final_std / init_std) ** f     f = (s - start) / (end - start), start < s < end
               = final_std                                  for s >= end

``s`` is the number of samples trained on. After every PPO update each std above the ceiling is set to it
(:func:`cap_noise_std`); below it the std is learned as before. ``final_std = 0`` turns the schedule off.
"""

from __future__ import annotations

import math

import torch


def noise_ceiling(samples: int, init_std: float, final_std: float, decay_samples: tuple[int, int]) -> float:
    """The action std's ceiling after ``samples`` samples (see the module docstring); ``math.inf`` when
    ``final_std`` is 0 (no schedule). ``decay_samples`` = (start, end) of the geometric decay [samples]."""
    if final_std <= 0.0:
        return math.inf
    start, end = decay_samples
    if samples <= start:
        return init_std
    if samples >= end:
        return final_std
    f = (samples - start) / (end - start)
    return init_std * (final_std / init_std) ** f


def noise_std(actor: torch.nn.Module) -> float:
    """The mean action std of ``actor``'s Gaussian output distribution as its parameters stand now (rsl-rl's
    ``output_std`` is the std of the last forward pass, before the update's last step and the cap)."""
    dist = actor.distribution
    lo, hi = dist.std_range
    with torch.no_grad():
        std = dist.std_param if hasattr(dist, "std_param") else dist.log_std_param.exp()
        return float(std.clamp(lo, hi).mean())


def cap_noise_std(actor: torch.nn.Module, ceiling: float) -> None:
    """Lower every std of ``actor``'s Gaussian output distribution (rsl-rl-lib's ``GaussianDistribution``, its
    ``scalar`` or ``log`` parameterisation) that is above ``ceiling`` to it, in place."""
    if not math.isfinite(ceiling):
        return
    dist = actor.distribution
    with torch.no_grad():
        if hasattr(dist, "std_param"):
            dist.std_param.clamp_(max=ceiling)
        else:
            dist.log_std_param.clamp_(max=math.log(ceiling))
