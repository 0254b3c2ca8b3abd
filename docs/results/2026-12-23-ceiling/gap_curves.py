"""Redraws gap_curves.png: task 2.2's training-episode vx (sampled with the exploration noise) and evaluated vx (the
mean action, as deployed) against samples, and the action std, for the fine-term run without the ceiling
(../2026-12-23-fine/t22_fine_s1) and this folder's runs with it; prints both at the last evaluation. The training
episodes' mean vx also counts each episode's start from the reference state (and the falls), so it lies below the
evaluated vx even without noise: the clean comparison of the two ways to act is ``*_gap.json``
(bench/noise_gap.py: the same robots, start states and 20 s, mean action against sampled).

    python docs/results/2026-12-23-ceiling/gap_curves.py
"""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = Path(__file__).resolve().parent
FINE = HERE.parent / "2026-12-23-fine"
RUNS = (("t22_fine_s1 (std ceiling 0.15 from 5-8 M)", FINE / "t22_fine_s1_progress.csv", "0.5"),
        ("t22_ceil_s1 (0.05 from 3-5 M)", HERE / "t22_ceil_s1_progress.csv", "C0"),
        ("t22_ceil_s2", HERE / "t22_ceil_s2_progress.csv", "C1"),
        ("t22_ceil_s3", HERE / "t22_ceil_s3_progress.csv", "C2"))


def _rows(path: Path) -> list[dict]:
    with path.open() as f:
        return [r for r in csv.DictReader(f) if r["eval_vx"]]


def main() -> None:
    fig, (ax, ax_std) = plt.subplots(2, 1, figsize=(6.5, 6.5), sharex=True, height_ratios=(2, 1))
    print(f"{'run':44s} {'samples':>9s} {'training vx':>12s} {'evaluated vx':>13s} {'gap':>7s} {'std':>6s}")
    for label, path, colour in RUNS:
        rows = _rows(path)
        m = [int(r["samples"]) / 1e6 for r in rows]
        ax.plot(m, [float(r["vx"]) for r in rows], "--", color=colour, lw=1.2)
        ax.plot(m, [float(r["eval_vx"]) for r in rows], "-", color=colour, lw=1.5, label=label)
        ax_std.plot(m, [float(r["action_std"]) for r in rows], color=colour, lw=1.5)
        last = rows[-1]
        tv, ev = float(last["vx"]), float(last["eval_vx"])
        print(f"{label:44s} {m[-1]:8.2f}M {tv:+12.3f} {ev:+13.3f} {ev - tv:+7.3f} {float(last['action_std']):6.3f}")
    ax.axhline(0.6, color="k", lw=0.8)
    ax.axhspan(0.54, 0.66, color="k", alpha=0.06)
    ax.set_ylabel("vx [m/s]: evaluated (solid), training (dashed)")
    ax.set_title("task 2.2 (ref +0.15 -> +0.6 m/s): deployed (mean) and trained (sampled) speed", fontsize=10)
    ax.legend(fontsize=7, loc="upper left")
    ax_std.set_ylabel("action std [rad]")
    ax_std.set_xlabel("samples [M]")
    fig.tight_layout()
    out = HERE / "gap_curves.png"
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
