"""The G1 with and without the hops term, seeds 1-4: training episode length and evaluated speed against samples.

    python docs/results/2026-12-20-hops/curves.py   # writes g1_hops_curves.png beside this file

Solid: this folder's runs (``stance_fell10_slip4_fine_cycle_hops.toml``); dashed: the same reward file without
the term (``../2026-12-20-drift/g1_slip4_fine_cycle_seed*_progress.csv``). A dot marks each evaluation that
walked by criterion v2; each run stops at its first stable walk.
"""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = Path(__file__).parent
RUNS = {f"hops, seed {s}": (HERE / f"g1_hops_seed{s}_progress.csv", "-", f"C{s - 1}") for s in (1, 2, 3, 4)}
RUNS |= {f"no hops term, seed {s}": (HERE.parent / "2026-12-20-drift" / f"g1_slip4_fine_cycle_seed{s}_progress.csv",
                                      "--", f"C{s - 1}") for s in (1, 2, 3, 4)}


def main() -> None:
    fig, (ax_len, ax_vx) = plt.subplots(1, 2, figsize=(11, 4))
    for label, (path, style, color) in RUNS.items():
        with open(path) as f:
            rows = list(csv.DictReader(f))
        m = [float(r["samples"]) / 1e6 for r in rows]
        ax_len.plot(m, [float(r["episode_length_s"]) for r in rows], style, color=color, label=label)
        ev = [r for r in rows if r["eval_vx"]]
        ax_vx.plot([float(r["samples"]) / 1e6 for r in ev], [float(r["eval_vx"]) for r in ev], style, color=color,
                   label=label)
        walked = [r for r in ev if r["walks"] in ("True", "1", "true")]
        ax_vx.plot([float(r["samples"]) / 1e6 for r in walked], [float(r["eval_vx"]) for r in walked], "o",
                   color=color, ms=4)
    ax_len.set(xlabel="samples [M]", ylabel="mean training episode [s]", title="episode length (20 s: no fall)")
    ax_vx.axhspan(0.36, 0.44, color="0.9", zorder=0)
    ax_vx.set(xlabel="samples [M]", ylabel="evaluated vx [m/s]", title="evaluated speed (target 0.4; dots: walks)")
    ax_len.legend(fontsize=7)
    fig.suptitle("The G1, task 1.1: the hops term (solid) against the same rewards without it (dashed)")
    fig.tight_layout()
    fig.savefig(HERE / "g1_hops_curves.png", dpi=110)


if __name__ == "__main__":
    main()
