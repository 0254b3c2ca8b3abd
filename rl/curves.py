"""Learning curves: the paper's panels (Performance, Imitation, mean w^P over iterations)."""

from __future__ import annotations

import csv
from pathlib import Path

from gaitref.errors import GaitrefError
from gaitref.plotting import _pyplot, save_figure

NEEDED = ("iteration", "performance", "imitation", "omega_mean", "episode_length_s")


def read_progress(run: Path) -> dict[str, list[float]]:
    """Columns of ``RUN/progress.csv`` as floats (empty cells NaN); a damaged file is a GaitrefError."""
    path = Path(run) / "progress.csv"
    if not Path(run).is_dir():
        raise GaitrefError(f"{run} is not a training run folder")
    try:
        with path.open(newline="") as f:
            rows = list(csv.DictReader(f))
    except FileNotFoundError as e:
        raise GaitrefError(f"{run} is not a training run (no progress.csv)") from e
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise GaitrefError(f"cannot read {path}: {' '.join(str(e).split())}") from e
    if not rows:
        raise GaitrefError(f"{path} has no iterations yet")
    missing = [k for k in NEEDED if k not in rows[0]]
    if missing:
        raise GaitrefError(f"{path} is not a gaitref progress file (no columns {missing})")
    out: dict[str, list[float]] = {k: [] for k in rows[0] if k is not None}
    for i, r in enumerate(rows):
        try:
            for k in out:
                v = r[k]
                out[k].append(float(v) if v not in ("", None) else float("nan"))
        except (TypeError, ValueError) as e:
            raise GaitrefError(f"{path}: row {i + 2} is not numeric ({e})") from e
    return out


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
