"""Figures: a reference like the paper's Fig. 4, and (later) check and learning-curve panels."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from gaitref.keyframes import APEX, BODY, LEFT, LIFT_OFF, RIGHT, TOUCH_DOWN

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from gaitref.reference import Reference

COLORS = {BODY: "tab:red", LEFT: "tab:blue", RIGHT: "tab:green"}
MARKERS = {LIFT_OFF: "^", APEX: "o", TOUCH_DOWN: "v"}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig: Figure, out: str | Path) -> Path:
    """Save atomically (temporary file, then rename) and close the figure."""
    out = Path(out)
    suffix = out.suffix or ".png"
    fd, tmp = tempfile.mkstemp(prefix=f".{out.name}.", suffix=suffix, dir=out.parent if str(out.parent) else ".")
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=120, bbox_inches="tight")
        os.chmod(tmp, 0o644)
        os.replace(tmp, out)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    finally:
        _pyplot().close(fig)
    return out


def plot_reference(ref: Reference, out: str | Path) -> Path:
    """Sagittal x-z paths of the body (red) and feet (blue left, green right) with critical frames, plus joints."""
    plt = _pyplot()
    g = ref.meta["gait"]
    fig = plt.figure(figsize=(12, 8))
    ax = fig.add_subplot(2, 1, 1)
    ax.plot(ref.base_pos[:, 0], ref.base_pos[:, 2], color=COLORS[BODY], label="body")
    for i, side in enumerate((LEFT, RIGHT)):
        ax.plot(ref.foot_pos[:, i, 0], ref.foot_pos[:, i, 2], color=COLORS[side],
                label="left foot" if side == LEFT else "right foot")
    kf = ref.keyframes
    for side in (LEFT, RIGHT):
        for kind, marker in MARKERS.items():
            rows = kf[(kf[:, 1] == side) & (kf[:, 2] == kind)]
            ax.scatter(rows[:, 3], rows[:, 5], color=COLORS[side], marker=marker, s=28, zorder=3)
    body = kf[kf[:, 1] == BODY]
    ax.scatter(body[:, 3], body[:, 5], color=COLORS[BODY], marker="s", s=18, zorder=3, label="critical frames")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.set_title(f"{ref.meta['robot']['name']}: vx={g['vx']:+.2f} m/s vy={g['vy']:+.2f} m/s wz={g['wz']:+.2f} rad/s "
                 "(markers: ^ lift-off, o apex, v touch-down, square body)")
    ax.legend(loc="upper right", fontsize=8)
    ax.grid(alpha=0.3)
    ax2 = fig.add_subplot(2, 1, 2)
    names = ref.joint_names
    for j in ref.imitated_index:
        style = "-" if names[j].startswith("left") else "--"
        ax2.plot(ref.time, ref.joint_pos[:, j], style, label=names[j], lw=1)
    ax2.set_xlabel("time [s]")
    ax2.set_ylabel("joint position [rad]")
    ax2.legend(ncol=4, fontsize=7, loc="upper right")
    ax2.grid(alpha=0.3)
    return save_figure(fig, out)


def phase_average(x: np.ndarray, phase: np.ndarray, bins: int = 50) -> np.ndarray:
    """Mean of ``x`` (n, ...) per phase bin: ``(bins, ...)``."""
    idx = np.minimum((phase * bins).astype(int), bins - 1)
    return np.stack([x[idx == b].mean(axis=0) for b in range(bins)])
