"""MOS task 2.3 with the steered clock: starts toward the command against starts anywhere in the range.

    python docs/results/2026-12-21-toward/curves.py   # writes toward_curves.png beside this file

Solid: this folder's runs (``--clock-starts toward``; ``_hops`` runs add the hops term); dashed: the same seeds
with starts anywhere in -1.3..1.3 (``../2026-12-21-steered/t23_steercoarse_fix_s*``). One colour per seed; a dot
marks each evaluation that walked by criterion v2. Left: the evaluated vx against samples; right: the mean
phase rate over each iteration's training steps (negative: the reference played backwards in time).
"""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = Path(__file__).parent
RANGE_RUNS = sorted((HERE.parent / "2026-12-21-steered").glob("t23_steercoarse_fix_s*_progress.csv"))


def main() -> None:
    fig, (ax_vx, ax_rate) = plt.subplots(1, 2, figsize=(12, 4.5))
    for path in sorted(HERE.glob("*_progress.csv")) + RANGE_RUNS:
        name = path.name[: -len("_progress.csv")]
        seed = int(name.split("_s")[-1])
        style = "--" if path in RANGE_RUNS else (":" if "_hops" in name else "-")
        color = f"C{seed - 1}"
        with open(path) as f:
            rows = list(csv.DictReader(f))
        ev = [r for r in rows if r["eval_vx"]]
        ax_vx.plot([float(r["samples"]) / 1e6 for r in ev], [float(r["eval_vx"]) for r in ev], style, color=color,
                   label=name)
        walked = [r for r in ev if r["walks"] in ("True", "1", "true")]
        ax_vx.plot([float(r["samples"]) / 1e6 for r in walked], [float(r["eval_vx"]) for r in walked], "o",
                   color=color, ms=4)
        ax_rate.plot([float(r["samples"]) / 1e6 for r in rows], [float(r["clock_rate"]) for r in rows], style,
                     color=color, label=name)
    ax_vx.axhline(0.6, color="0.6", lw=0.8)
    ax_vx.axhline(0.54, color="0.6", lw=0.8, ls=":")
    ax_vx.set(xlabel="samples [M]", ylabel="evaluated vx [m/s]",
              title="task 2.3: evaluated speed (target 0.6, criterion 0.54; dots: walks)")
    ax_vx.legend(fontsize=6)
    ax_rate.axhline(0.0, color="0.6", lw=0.8)
    ax_rate.set(xlabel="samples [M]", ylabel="mean phase rate [x reference]",
                title="the steered clock's rate (training)")
    ax_rate.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(HERE / "toward_curves.png", dpi=110)


if __name__ == "__main__":
    main()
