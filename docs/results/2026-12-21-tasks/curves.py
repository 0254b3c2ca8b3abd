"""One setting on tasks 1.2, 2.2, 2.3, 1.3: evaluated vx (1.3: yaw rate) against samples, beside each baseline.

    python docs/results/2026-12-21-tasks/curves.py          # writes tasks_curves.png beside this file
    python docs/results/2026-12-21-tasks/curves.py FOLDER   # the same for another folder's runs

One panel per task: this folder's runs of the task in colour (one colour per setting, the line style by
seed), the task's baseline runs in thin grey (``BASELINES``: the KL target 0.03 with the default rewards, or
for 2.3 with the hops term; for 2.3 also seeds 1-3 of the same setting, ``../2026-12-21-kl/``). A dot marks
each periodic evaluation that walked by criterion v2, a ring the first stable walk; grey lines: the target
and the criterion's tolerance (vx 0.6 and 0.54; for 1.3 wz -1.0 and -0.9).
"""

from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = Path(__file__).parent
#: Per task: the baseline runs' progress files (globs relative to docs/results/).
BASELINES = {
    "t12": ["2026-12-21-tasks/t12_base_s*_progress.csv", "2026-12-21-clock/t12_ref_s*_progress.csv"],
    "t22": ["2026-12-21-tasks/t22_base_s*_progress.csv", "2026-12-21-clock/t22_ref_s*_progress.csv"],
    "t23": ["2026-12-21-targets/t23_toward_hops_s*_progress.csv", "2026-12-21-kl/t23_kl06_head_late_s*_progress.csv"],
    "t13": ["2026-12-21-targets/t13_*s1_progress.csv", "2026-12-21-late/t13_base_s*_progress.csv"],
}
#: Per task: the evaluated quantity plotted (a progress.csv column, its label, limits, target and tolerance line).
QUANTITY = {"t13": ("eval_wz", "evaluated wz [rad/s]", (-1.2, 0.3), (-1.0, -0.9))}
VX = ("eval_vx", "evaluated vx [m/s]", (0.0, 0.75), (0.6, 0.54))
TITLES = {"t12": "task 1.2 (ref +0.4)", "t22": "task 2.2 (ref +0.15)", "t23": "task 2.3 (ref -0.4)", "t13": "task 1.3"}


def _name(path: Path) -> str:
    return path.name[: -len("_progress.csv")]


def _setting(name: str) -> str:
    return name.rsplit("_s", 1)[0]


def _seed(name: str) -> int:
    return int(name.rsplit("_s", 1)[1].split("_")[0])


def _curve(ax, path: Path, color: str, style: str, width: float, label: str | None, column: str = "eval_vx") -> None:
    with open(path) as f:
        ev = [r for r in csv.DictReader(f) if r["eval_vx"]]
    ax.plot(
        [float(r["samples"]) / 1e6 for r in ev],
        [float(r[column]) for r in ev],
        style,
        color=color,
        lw=width,
        label=label,
    )
    walked = [r for r in ev if r["walks"] == "1"]
    ax.plot([float(r["samples"]) / 1e6 for r in walked], [float(r[column]) for r in walked], "o", color=color, ms=4)
    walking = path.parent / f"{_name(path)}_walking.json"
    stable = json.loads(walking.read_text())["stable_walk"] if walking.exists() else None
    if stable:
        axis = {"eval_vx": 0, "eval_vy": 1, "eval_wz": 2}[column]
        ax.plot(stable["samples"] / 1e6, stable["report"]["achieved"][axis], "o", ms=11, mfc="none", color=color)


def main(folder: Path = HERE) -> None:
    tasks = [t for t in BASELINES if list(folder.glob(f"{t}_*_progress.csv"))]
    fig, axes = plt.subplots(1, len(tasks), figsize=(5 * len(tasks), 4.5), squeeze=False)
    for ax, task in zip(axes[0], tasks, strict=True):
        column, ylabel, ylim, lines = QUANTITY.get(task, VX)
        ours = [p for p in sorted(folder.glob(f"{task}_*_progress.csv")) if "_base_" not in p.name]
        settings = sorted({_setting(_name(p)) for p in ours})
        for p in ours:
            style = ("-", "--", ":", "-.")[(_seed(_name(p)) - 1) % 4]
            _curve(ax, p, f"C{settings.index(_setting(_name(p)))}", style, 1.3, _name(p), column)
        for pattern in BASELINES[task]:
            for p in sorted(HERE.parent.glob(pattern)):
                _curve(ax, p, "0.55", "-", 0.7, f"{p.parent.name[11:]}/{_name(p)}", column)
        for y in lines:
            ax.axhline(y, color="0.6", lw=0.8)
        ax.set(xlabel="samples [M]", ylabel=ylabel, ylim=ylim, title=TITLES[task])
        ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(folder / "tasks_curves.png", dpi=110)


if __name__ == "__main__":
    main(Path(sys.argv[1]).resolve() if len(sys.argv) > 1 else HERE)
