"""The average of consecutive checkpoints of a run: one policy from a window of them (issue 26).

A command-box run's later checkpoints differ by chance in where they fall: scored over the 2400 held-out starts of
``bench/box_fall_rate.py``, each of ``docs/results/2026-12-25-gains/``'s three runs had checkpoints fallen 1-12 times
next to ones fallen 0 times, and no checkpoint both fall-free and within the gain band. PPO's iterates scatter around
the policy the late updates aim at; their mean (Polyak's averaging of iterates, stochastic weight averaging in
supervised learning) keeps what the checkpoints share and averages out what each one got by chance. Late in
training the checkpoints lie in one basin (the same initial weights, small steps under an adaptive learning rate),
so their parameters can be averaged directly.

Each network's observation normaliser (rsl-rl's ``EmpiricalNormalization``: ``(x - mean) / (std + eps)``) is a
running mean of everything the run has seen, so it differs a little between checkpoints. Before averaging,
:func:`average_checkpoints` folds each checkpoint's normaliser into its first linear layer and re-expresses that layer
for the newest checkpoint's normaliser, which is exact per checkpoint: with ``s = std + eps``,

    W (x - m) / s + b  =  W'(x - m*) / s* + b',   W' = W s* / s,   b' = b + W (m* - m) / s

The average keeps the newest checkpoint's normalisers, optimiser state and iteration, so it loads wherever a
checkpoint does (``rl.runs.folder.load_checkpoint``) and exports as one (``rl.runs.export``). Its file,
``checkpoints/average_<first>-<last>.pt``, is not a ``model_<N>.pt``: a resumed run never continues from it.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from gaitref.atomic import atomic_output
from gaitref.errors import GaitrefError

#: rsl-rl's ``EmpiricalNormalization`` default ``eps``, added to the std it divides by (rsl_rl.modules.normalization).
NORMALIZER_EPS = 1e-2
#: The networks of a checkpoint that are averaged (PPO's actor and critic state dicts).
NETWORKS = ("actor_state_dict", "critic_state_dict")


def average_name(first: int, last: int) -> str:
    """The file name of the average of the checkpoints of iterations ``first`` .. ``last``."""
    return f"average_{first}-{last}.pt"


def onto_normalizer(state: dict[str, Any], mean: Any, std: Any, eps: float = NORMALIZER_EPS) -> dict[str, Any]:
    """A network's state dict re-expressed for the normaliser ``mean``, ``std`` (tensors shaped as its own): its
    first linear layer ``mlp.0`` takes the normaliser's change, the normaliser's buffers become ``mean``, ``std``
    (its ``_var`` ``std**2``), so it maps every input to the same output. A state without a normaliser is returned
    as it is."""
    if "obs_normalizer._mean" not in state:
        return dict(state)
    m, s = state["obs_normalizer._mean"], state["obs_normalizer._std"] + eps
    w, b = state["mlp.0.weight"], state["mlp.0.bias"]
    out = dict(state)
    out["mlp.0.weight"] = w * ((std + eps) / s)  # (out, in) * (1, in)
    out["mlp.0.bias"] = b + (w * ((mean - m) / s)).sum(dim=-1)
    out["obs_normalizer._mean"], out["obs_normalizer._std"] = mean.clone(), std.clone()
    out["obs_normalizer._var"] = std.square()
    return out


def average_states(states: list[dict[str, Any]]) -> dict[str, Any]:
    """The mean of networks' state dicts (same keys and shapes), each first put on the last one's normaliser
    (:func:`onto_normalizer`); integer buffers (the normaliser's count) are the last one's."""
    import torch

    if not states:
        raise GaitrefError("nothing to average: no checkpoint given")
    last = states[-1]
    if any(set(s) != set(last) for s in states):
        raise GaitrefError("these checkpoints do not hold the same networks: they cannot be averaged")
    mean, std = last.get("obs_normalizer._mean"), last.get("obs_normalizer._std")
    folded = [onto_normalizer(s, mean, std) if mean is not None else s for s in states]
    out = {}
    for k, v in last.items():
        if not torch.is_floating_point(v) or k.startswith("obs_normalizer."):
            out[k] = folded[-1][k]
            continue
        if any(s[k].shape != v.shape for s in folded):
            raise GaitrefError(f"these checkpoints differ in the shape of {k}: they cannot be averaged")
        out[k] = (torch.stack([s[k].double() for s in folded]).mean(dim=0)).to(v.dtype)
    return out


def average_checkpoints(paths: list[Path], out: Path) -> Path:
    """Write to ``out`` (atomically) the checkpoint whose actor and critic are the mean of those of ``paths``
    (oldest first; module docstring), the rest the newest's; returns ``out``. Each file is read with
    ``weights_only=True`` (``rl.runs.folder.read_checkpoint``); a layout that differs raises GaitrefError."""
    import torch

    from rl.runs.folder import read_checkpoint

    read = [read_checkpoint(Path(p)) for p in paths]
    if not read:
        raise GaitrefError("nothing to average: no checkpoint given")
    avg = dict(read[-1])
    for net in NETWORKS:
        avg[net] = average_states([d[net] for d in read])
    avg["averaged_iterations"] = [int(d["iter"]) for d in read]
    with atomic_output(Path(out)) as tmp, tmp.open("wb") as f:
        torch.save(avg, f)
        f.flush()
        os.fsync(f.fileno())
    return Path(out)
