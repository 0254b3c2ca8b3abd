"""The learned clock against the reference's, MOS: evaluated speed and the mean phase rate against samples.

    python docs/results/2026-12-21-clock/curves.py   # writes clock_curves.png beside this file

Reads every ``<name>_progress.csv`` here; a name with ``clock`` is a learned-clock run (solid), the others run on
the reference's clock (dashed); one colour per task and reward file. A dot marks each evaluation that walked
by criterion v2. The right panel shows the learned clock's mean rate over each iteration's training steps
(1: the reference's rhythm).
"""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = Path(__file__).parent


def _family(name: str) -> str:
    """A run's task, reward file and seed without its clock: runs of one family share a colour."""
    return name.replace("_clock", "").replace("_ref", "")


def main() -> None:
    runs = sorted(HERE.glob("*_progress.csv"))
    families = sorted({_family(p.name[: -len("_progress.csv")]) for p in runs})
    fig, (ax_vx, ax_rate) = plt.subplots(1, 2, figsize=(12, 4.5))
    for path in runs:
        name = path.name[: -len("_progress.csv")]
        learned = "_clock" in name
        color = f"C{families.index(_family(name)) % 10}"
        with open(path) as f:
            rows = list(csv.DictReader(f))
        ev = [r for r in rows if r["eval_vx"]]
        ax_vx.plot([float(r["samples"]) / 1e6 for r in ev], [float(r["eval_vx"]) for r in ev],
                   "-" if learned else "--", color=color, label=name)
        walked = [r for r in ev if r["walks"] in ("True", "1", "true")]
        ax_vx.plot([float(r["samples"]) / 1e6 for r in walked], [float(r["eval_vx"]) for r in walked], "o",
                   color=color, ms=4)
        if learned and "clock_rate" in rows[0]:
            ax_rate.plot([float(r["samples"]) / 1e6 for r in rows], [float(r["clock_rate"]) for r in rows],
                         color=color, label=name)
    ax_vx.axhline(0.6, color="0.6", lw=0.8)
    ax_vx.set(xlabel="samples [M]", ylabel="evaluated vx [m/s]",
              title="evaluated speed (dashed: reference clock; dots: walks)")
    ax_vx.legend(fontsize=6)
    ax_rate.axhline(1.0, color="0.6", lw=0.8)
    ax_rate.set(xlabel="samples [M]", ylabel="mean phase rate [x reference]",
                title="the learned clock's rate (training)")
    ax_rate.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(HERE / "clock_curves.png", dpi=110)


if __name__ == "__main__":
    main()
