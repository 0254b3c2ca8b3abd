"""The G1 with and without the exploration noise's ceiling: action std, speed with and without noise, episode length.

    python docs/results/2026-12-20-noise/curves.py   # writes noise_curves.png beside this file, prints the table

Every g1_<name>_progress.csv here is one G1 run with the ceiling (rl/training/noise.py); the baselines are the same
settings without it, seeds 1-3 of docs/results/2026-12-20-g1 (g1_bent_fell10_kl0.05_dm0.5_seed*). The speed
panel draws the periodic evaluation's vx (the mean action, solid) and the training episodes' vx (with the
noise, dotted): where they part, training rewards a gait the deployed policy does not walk.
"""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = Path(__file__).parent
BASELINES = sorted((HERE.parent / "2026-12-20-g1").glob("g1_bent_fell10_kl0.05_dm0.5_seed*_progress.csv"))


def _rows(path: Path) -> list[dict]:
    with open(path) as f:
        return list(csv.DictReader(f))


def main() -> None:
    runs = {f"no ceiling, {p.name.split('_')[-2]} (2026-12-20-g1)": p for p in BASELINES}
    runs.update({p.name[: -len("_progress.csv")]: p for p in sorted(HERE.glob("g1_*_progress.csv"))})
    fig, (ax_std, ax_vx, ax_ep) = plt.subplots(1, 3, figsize=(16, 4.5))
    print("| run | mean episode >= 15 s at | last evaluation: samples, vx mean action | training vx (noisy) | std |")
    print("|---|---|---|---|---|")
    for i, (label, path) in enumerate(runs.items()):
        rows = _rows(path)
        style = "--" if label.startswith("no ceiling") else "-"
        color = f"C{i}"
        m = [float(r["samples"]) / 1e6 for r in rows]
        ax_std.plot(m, [float(r["action_std"]) for r in rows], style, color=color, label=label)
        ev = [r for r in rows if r.get("eval_vx") not in (None, "")]
        ax_vx.plot([float(r["samples"]) / 1e6 for r in ev], [float(r["eval_vx"]) for r in ev], style, color=color,
                   label=label)
        ax_vx.plot(m, [float(r["vx"]) for r in rows], ":", color=color, lw=0.8)
        ax_ep.plot(m, [float(r["episode_length_s"]) for r in rows], style, color=color, label=label)
        up = next((r for r in rows if float(r["episode_length_s"]) >= 15.0), None)
        at = f"{float(up['wall_s']):.0f} s, {float(up['samples']) / 1e6:.2f} M" if up else "not reached"
        last = ev[-1]
        print(f"| {label} | {at} | {float(last['samples']) / 1e6:.2f} M: {float(last['eval_vx']):+.3f} | "
              f"{float(rows[-1]['vx']):+.3f} | {float(rows[-1]['action_std']):.3f} |")
    ax_std.set(xlabel="samples [M]", ylabel="mean action std [rad]", title="exploration noise")
    ax_vx.axhspan(0.35, 0.45, color="0.9")
    ax_vx.set(xlabel="samples [M]", ylabel="vx [m/s]", ylim=(0.0, 0.7),
              title="vx: evaluation (mean action) vs training (dotted)")
    ax_ep.set(xlabel="samples [M]", ylabel="mean training episode [s]", title="episode length (20 s max)")
    ax_std.legend(fontsize=7)
    fig.suptitle("G1, task 1.1 (vx 0.4), 15 min each, AMD EPYC 2 vCPUs: the noise's ceiling against the slowdown")
    fig.tight_layout()
    out = HERE / "noise_curves.png"
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
