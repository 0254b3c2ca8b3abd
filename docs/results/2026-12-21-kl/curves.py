"""The KL target's runs against the 0.03 baseline: evaluated vx and wz against samples.

    python docs/results/2026-12-21-kl/curves.py   # writes kl_curves.png beside this file

Task 2.3 (target vx +0.6): this folder's ``t23_*`` runs, one colour per setting (solid: seed 1, dashed: seed 2,
dotted: seed 3), and the baseline, the KL target 0.03 runs of ``../2026-12-21-targets/`` with the hops term
(thin grey); a dot marks each periodic evaluation that walked by criterion v2, a ring the first stable walk.
Left: vx (grey lines: the target 0.6 and the criterion's 0.54); right: wz (grey lines: the criterion's +-0.1
rad/s).
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = Path(__file__).parent
BASELINE = HERE.parent / "2026-12-21-targets"


def _evaluations(path: Path) -> list[dict]:
    with open(path) as f:
        return [r for r in csv.DictReader(f) if r["eval_vx"]]


def _name(path: Path) -> str:
    return path.name[: -len("_progress.csv")]


def _setting(path: Path) -> str:
    return _name(path).rsplit("_s", 1)[0]


def _seed(name: str) -> int:
    return int(name.split("_s")[-1].split("_")[0])


def main() -> None:
    fig, (ax_vx, ax_wz) = plt.subplots(1, 2, figsize=(12, 4.5))
    ours = sorted(HERE.glob("t23_*_progress.csv"))
    settings = sorted({_setting(p) for p in ours})
    runs = [
        (p, f"C{settings.index(_setting(p))}", ("-", "--", ":", "-.")[(_seed(_name(p)) - 1) % 4], 1.3) for p in ours
    ]
    runs += [(p, "0.55", "-", 0.7) for p in sorted(BASELINE.glob("t23_toward_hops_s*_progress.csv"))]
    for path, color, style, width in runs:
        name = _name(path)
        ev = _evaluations(path)
        samples = [float(r["samples"]) / 1e6 for r in ev]
        walked = [r for r in ev if r["walks"] == "1"]
        stable = json.loads((path.parent / f"{name}_walking.json").read_text())["stable_walk"]
        for ax, key, index in ((ax_vx, "eval_vx", 0), (ax_wz, "eval_wz", 2)):
            ax.plot(
                samples, [float(r[key]) for r in ev], style, color=color, lw=width, label=name if ax is ax_vx else None
            )
            ax.plot(
                [float(r["samples"]) / 1e6 for r in walked], [float(r[key]) for r in walked], "o", color=color, ms=4
            )
            if stable:
                ax.plot(
                    stable["samples"] / 1e6, stable["report"]["achieved"][index], "o", ms=11, mfc="none", color=color
                )
    for y in (0.6, 0.54):
        ax_vx.axhline(y, color="0.6", lw=0.8)
    for y in (0.1, -0.1):
        ax_wz.axhline(y, color="0.6", lw=0.8)
    ax_vx.set(
        xlabel="samples [M]",
        ylabel="evaluated vx [m/s]",
        ylim=(0.0, 0.7),
        title="task 2.3: vx (colours: this folder; grey: KL 0.03 with the hops term)",
    )
    ax_wz.set(xlabel="samples [M]", ylabel="evaluated wz [rad/s]", ylim=(-0.5, 0.5), title="task 2.3: yaw rate")
    ax_vx.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(HERE / "kl_curves.png", dpi=110)


if __name__ == "__main__":
    main()
