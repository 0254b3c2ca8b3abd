"""Figures: a reference like the paper's Fig. 4, a gait library's grid, and check panels."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from gaitref.atomic import atomic_output
from gaitref.authoring.keyframes import APEX, BODY, LEFT, LIFT_OFF, RIGHT, TOUCH_DOWN

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from gaitref.authoring.library import GaitLibrary
    from gaitref.authoring.reference import Reference

COLORS = {BODY: "tab:red", LEFT: "tab:blue", RIGHT: "tab:green"}
MARKERS = {LIFT_OFF: "^", APEX: "o", TOUCH_DOWN: "v"}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig: Figure, out: str | Path) -> Path:
    """Save atomically (temporary file, then rename) and close the figure."""
    try:
        with atomic_output(out) as tmp:
            fig.savefig(tmp, dpi=120, bbox_inches="tight")
    finally:
        _pyplot().close(fig)
    return Path(out)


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


def plot_check(ref: Reference, runs: dict[str, object], fall_height: float, out: str | Path) -> Path:
    """Base height, forward progress vs the reference, and tracking error over time, falls marked.

    ``runs`` maps a label ("reference", "control") to a :class:`gaitref.simulation.playback.Trace`.
    """
    from gaitref.simulation.playback import reference_base_pose

    plt = _pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(10, 9), sharex=True)
    colors = {"reference": "tab:red", "control": "tab:gray"}
    for label, tr in runs.items():
        c = colors.get(label, None)
        axes[0].plot(tr.time, tr.base_pos[:, 2], color=c, label=f"{label} run")
        fwd = tr.base_pos[:, :2] - tr.base_pos[0, :2]
        heading0 = tr.base_rpy[0, 2]
        axes[1].plot(tr.time, fwd[:, 0] * np.cos(heading0) + fwd[:, 1] * np.sin(heading0), color=c,
                     label=f"{label} run")
        err = np.abs(tr.q[:, ref.imitated_index] - tr.q_ref[:, ref.imitated_index])
        axes[2].plot(tr.time, err.mean(axis=1), color=c, label=f"{label} run, mean")
        axes[2].plot(tr.time, err.max(axis=1), color=c, lw=0.7, ls=":", label=f"{label} run, max")
        if tr.fall_index is not None:
            t = tr.time[tr.fall_index]
            for ax in axes:
                ax.axvline(t, color=c, ls="--", lw=1)
            axes[0].annotate("fall", (t, tr.base_pos[tr.fall_index, 2]), color=c, xytext=(5, 10),
                             textcoords="offset points")
    t_ref = runs["reference"].time if "reference" in runs else next(iter(runs.values())).time
    pose = np.array([reference_base_pose(ref, t) for t in t_ref])
    axes[1].plot(t_ref, pose[:, 0] - ref.base_pos[0, 0], color="k", ls="--", lw=1, label="reference (intended)")
    axes[0].axhline(fall_height, color="k", lw=0.8, ls=":", label=f"fall height {fall_height} m")
    axes[0].set_ylabel("base height [m]")
    axes[1].set_ylabel("forward position [m]")
    axes[2].set_ylabel("joint tracking error [rad]")
    axes[2].set_xlabel("time [s]")
    g = ref.meta["gait"]
    axes[0].set_title(f"open-loop check, {ref.meta['robot']['name']}, reference vx={g['vx']:+.2f} vy={g['vy']:+.2f} "
                      f"wz={g['wz']:+.2f}")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    return save_figure(fig, out)


def plot_library(lib: GaitLibrary, out: str | Path) -> Path:
    """The grid of a gait library: one vx-vy panel per yaw rate, reachable points (dots) and the
    points IK could not reach (crosses), with the largest all-reachable box outlined."""
    plt = _pyplot()
    wz = lib.axes["wz"]
    cols = min(len(wz), 5)
    rows = -(-len(wz) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 3.0 * rows), squeeze=False, sharex=True, sharey=True)
    box = lib.reachable_box()
    vx, vy = np.meshgrid(lib.axes["vx"], lib.axes["vy"], indexing="ij")
    for k, ax in enumerate(axes.ravel()):
        if k >= len(wz):
            ax.axis("off")
            continue
        ok = lib.reachable[:, :, k]
        ax.scatter(vx[ok], vy[ok], s=14, color="C2", label="reachable")
        ax.scatter(vx[~ok], vy[~ok], s=18, marker="x", color="C3", label="IK cannot reach")
        if box is not None and box["wz"][0] <= wz[k] <= box["wz"][1]:
            (x0, x1), (y0, y1) = box["vx"], box["vy"]
            ax.add_patch(plt.Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ls="--", color="k", lw=0.8))
        ax.set_title(f"wz = {wz[k]:+g} rad/s", fontsize=9)
        ax.grid(alpha=0.3)
        if k % cols == 0:
            ax.set_ylabel("vy [m/s]")
        if k >= (rows - 1) * cols:
            ax.set_xlabel("vx [m/s]")
    axes[0, 0].legend(fontsize=7, loc="lower left")
    fig.suptitle(f"gait library of {lib.meta['robot']['name']}: {int(lib.reachable.sum())} of {lib.reachable.size} "
                 "points reachable (dashed: the largest all-reachable box)")
    fig.tight_layout()
    return save_figure(fig, out)
