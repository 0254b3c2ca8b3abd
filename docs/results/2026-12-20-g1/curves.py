"""Episode length and evaluated speed against samples for the G1 runs of this folder and their baseline.

    python docs/results/2026-12-20-g1/curves.py   # writes g1_curves.png beside this file, prints the table

The table: for each run, when the mean training episode first reached 15 s (of 20), and the evaluated speed at
the last evaluation without a fall.

Every <name>_progress.csv here is one run; the baseline (the stance rewards alone, seed 1, 2026-12-18) is read
from docs/results/2026-12-18-stance-anchor/g1_stance_seed1_progress.csv.
"""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = Path(__file__).parent
BASELINE = HERE.parent / "2026-12-18-stance-anchor" / "g1_stance_seed1_progress.csv"


def _rows(path: Path) -> list[dict]:
    with open(path) as f:
        return list(csv.DictReader(f))


def main() -> None:
    runs = {"stance rewards (2026-12-18, baseline)": BASELINE}
    runs.update({p.name[: -len("_progress.csv")]: p for p in sorted(HERE.glob("*_progress.csv"))})
    fig, (ax_ep, ax_vx) = plt.subplots(1, 2, figsize=(12, 4.5))
    print("| run | mean episode >= 15 s at | samples | last fall-free evaluation: vx [m/s] |")
    print("|---|---|---|---|")
    for label, path in runs.items():
        rows = _rows(path)
        up = next((r for r in rows if float(r["episode_length_s"]) >= 15.0), None)
        last_ok = [r for r in rows if r.get("eval_vx") not in (None, "") and r["eval_falls"] == "0"]
        reached = f"{float(up['wall_s']):.0f} s | {int(up['samples']) / 1e6:.2f} M" if up else "not in the run | -"
        speed = f"{float(last_ok[-1]['eval_vx']):+.3f}" if last_ok else "-"
        print(f"| {label} | {reached} | {speed} |")
        m = [float(r["samples"]) / 1e6 for r in rows]
        line, = ax_ep.plot(m, [float(r["episode_length_s"]) for r in rows], label=label, lw=1.2)
        ev = [r for r in rows if r.get("eval_vx") not in (None, "")]
        ok = [r for r in ev if r["eval_falls"] == "0"]
        ax_vx.plot([float(r["samples"]) / 1e6 for r in ok], [float(r["eval_vx"]) for r in ok], "o-", ms=3,
                   color=line.get_color(), label=label)
    ax_ep.set(xlabel="samples [M]", ylabel="mean training episode [s] (20 s max)", title="G1, task 1.1: staying up")
    ax_vx.axhline(0.4, color="k", lw=0.8, ls="--")
    ax_vx.axhspan(0.35, 0.45, color="k", alpha=0.08)
    ax_vx.set(xlabel="samples [M]", ylabel="evaluated vx [m/s] (evaluations without a fall)",
              title="speed once nothing falls (target 0.4 +- 0.05)")
    ax_ep.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(HERE / "g1_curves.png", dpi=110)


if __name__ == "__main__":
    main()
