"""Issue 26's targets, the runs of this folder: the evaluated velocity against wall time.

    python docs/results/2026-12-21-targets/curves.py   # writes targets_curves.png beside this file

Left: task 2.3 (target vx +0.6), the ``--clock-starts toward`` runs of ``../2026-12-21-toward/`` resumed past
20 minutes (one colour per seed; dotted: with the hops term, ``coarse_speed_hops.toml``; a dot marks each
periodic evaluation that walked by criterion v2, a ring the first stable walk; the grey line the 20-minute
target). Right: tasks 1.2 and 1.3 (each run's evaluated vx, and for 1.3 also its wz, dashed, against the
target's -1.0 rad/s).
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = Path(__file__).parent


def _rows(path: Path) -> list[dict]:
    with open(path) as f:
        return [r for r in csv.DictReader(f) if r["eval_vx"]]


def main() -> None:
    fig, (ax23, ax1) = plt.subplots(1, 2, figsize=(12, 4.5))
    for path in sorted(HERE.glob("t23_*_progress.csv")):
        name = path.name[: -len("_progress.csv")]
        color = f"C{int(name.split('_s')[-1].split('_')[0]) - 1}"
        ev = _rows(path)
        minutes = [float(r["wall_s"]) / 60 for r in ev]
        style = ":" if "_hops" in name else "-"
        ax23.plot(minutes, [float(r["eval_vx"]) for r in ev], style, color=color, label=name)
        walked = [r for r in ev if r["walks"] == "1"]
        ax23.plot([float(r["wall_s"]) / 60 for r in walked], [float(r["eval_vx"]) for r in walked], "o",
                  color=color, ms=4)
        stable = json.loads((HERE / f"{name}_walking.json").read_text())["stable_walk"]
        if stable:
            ax23.plot(stable["wall_s"] / 60, stable["report"]["achieved"][0], "o", ms=11, mfc="none", color=color)
    ax23.axhline(0.6, color="0.6", lw=0.8)
    ax23.axhline(0.54, color="0.6", lw=0.8, ls=":")
    ax23.axvline(20, color="0.6", lw=0.8)
    ax23.set(xlabel="wall time [min]", ylabel="evaluated vx [m/s]", ylim=(0.0, 0.7),
             title="task 2.3 resumed (target 0.6, criterion 0.54; dots: walks, rings: stable)")
    ax23.legend(fontsize=7)
    for i, path in enumerate(sorted(HERE.glob("t1*_progress.csv"))):
        name = path.name[: -len("_progress.csv")]
        ev = _rows(path)
        minutes = [float(r["wall_s"]) / 60 for r in ev]
        ax1.plot(minutes, [float(r["eval_vx"]) for r in ev], "-", color=f"C{i + 3}", label=f"{name} vx")
        if name.startswith("t13"):
            ax1.plot(minutes, [float(r["eval_wz"]) for r in ev], "--", color=f"C{i + 3}", label=f"{name} wz")
    ax1.axhline(0.6, color="0.6", lw=0.8)
    ax1.axhline(0.5, color="0.6", lw=0.8, ls=":")
    ax1.axhline(-1.0, color="0.6", lw=0.8, ls="--")
    ax1.set(xlabel="wall time [min]", ylabel="evaluated vx [m/s] / wz [rad/s]",
            title="tasks 1.2 (vx 0.6) and 1.3 (vx 0.5, vy 0.2, wz -1.0)")
    ax1.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(HERE / "targets_curves.png", dpi=110)


if __name__ == "__main__":
    main()
