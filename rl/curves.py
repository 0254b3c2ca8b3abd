"""Learning curves: the paper's panels (Performance, Imitation, mean w^P over iterations)."""

from __future__ import annotations

import csv
from pathlib import Path

from gaitref.errors import GaitrefError
from gaitref.plotting import _pyplot, save_figure


def read_progress(run: Path) -> dict[str, list[float]]:
    path = Path(run) / "progress.csv"
    try:
        rows = list(csv.DictReader(path.open()))
    except FileNotFoundError as e:
        raise GaitrefError(f"{run} is not a training run (no progress.csv)") from e
    if not rows:
        raise GaitrefError(f"{path} has no iterations yet")
    return {k: [float(r[k]) if r[k] != "" else float("nan") for r in rows] for k in rows[0]}


def plot_runs(runs: list[Path], out: Path) -> Path:
    """One column of panels per metric, one line per run, x = iteration."""
    plt = _pyplot()
    panels = (("performance", "Performance"), ("imitation", "Imitation"), ("omega_mean", "mean $\\omega^P$"),
              ("episode_length_s", "episode length [s]"))
    fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.6))
    for run in runs:
        data = read_progress(run)
        for ax, (key, _) in zip(axes, panels, strict=True):
            ax.plot(data["iteration"], data[key], label=Path(run).name, lw=1.2)
    for ax, (key, title) in zip(axes, panels, strict=True):
        ax.set_title(title)
        ax.set_xlabel("iteration")
        ax.grid(alpha=0.3)
        if key == "performance":
            ax.axhline(0.5, color="k", ls=":", lw=0.8)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    return save_figure(fig, out)
