"""The report of a sweep, from its run folders alone: a table, learning curves, filmstrips, the paper's claims.

:func:`write_report` reads ``SWEEP/sweep.toml`` and every ``SWEEP/runs/<task>_<weighting>_s<seed>/``
(``progress.csv``, ``walking.json``, ``final_eval.json``, the policy) and writes into an output folder:

- ``reproduction.md``: one table row per run, the figures, and each of the paper's claims with a
  verdict computed from the table (:func:`claims`);
- ``reproduction_curves_1.png`` / ``_2.png``: Performance and Imitation vs samples for tasks 1.x and
  2.x (2.1 = 1.2), one line per strategy (the paper's Figs. 6 and 7);
- ``reproduction_weights.png``: mean r^P, r^I and w^P per step over training, Ada, tasks 1.1 and 2.2 (Fig. 8);
- ``reproduction_filmstrip_ada.png`` / ``_ni.png``: rendered frames of the deterministic policies (Figs. 5, 6).
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rl.runs.curves import read_progress
from rl.sweeps.sweep import FINAL_EVAL, SweepError, read_sweep
from rl.tasks import FIGURES, NI_OF

STRATEGIES = ("ada", "dm0.2", "dm0.5", "dm0.8", "ni")
LABELS = {"ada": "Ada", "dm0.2": "DM0.2", "dm0.5": "DM0.5", "dm0.8": "DM0.8", "ni": "NI"}
FINAL_WINDOW = 10  # iterations averaged for the "final" Performance and Imitation
#: A claim comparing strategies needs this many tasks, and a Performance gap above this margin (or the
#: seed noise, if larger) to count as a difference.
MIN_TASKS = 3
MIN_MARGIN = 0.02


@dataclass
class RunResult:
    """What the report needs of one finished run."""

    name: str
    task: str
    weighting: str
    seed: int
    progress: dict[str, list[float]]
    final_eval: dict[str, Any]
    walked: dict[str, Any] | None  # the first confirmed walk (walking.json's time_to_walk), or None
    path: Path
    extra: dict[str, Any] = field(default_factory=dict)
    stable: dict[str, Any] | None = None  # the first stable walk (walking.json's stable_walk), or None

    @property
    def samples(self) -> list[float]:
        return self.progress["samples"]

    def best(self, key: str) -> float:
        vals = [v for v in self.progress[key] if not math.isnan(v)]
        return max(vals) if vals else math.nan

    def disturbed_s(self) -> float:
        """Seconds of iterations slowed by other work on the machine: the excess of every iteration that
        took over 1.5x the run's median (a lower bound; samples are unaffected)."""
        t = [c + u for c, u in zip(self.progress.get("collect_s", []), self.progress.get("learn_s", []), strict=True)]
        if not t:
            return 0.0
        med = sorted(t)[len(t) // 2]
        return float(sum(x - med for x in t if x > 1.5 * med))

    def final(self, key: str) -> float:
        vals = [v for v in self.progress[key][-FINAL_WINDOW:] if not math.isnan(v)]
        return sum(vals) / len(vals) if vals else math.nan


def parse_run_name(name: str) -> tuple[str, str, int]:
    """``"1.1_dm0.5_s2"`` -> ``("1.1", "dm0.5", 2)``."""
    try:
        task, weighting, seed = name.rsplit("_", 2)
        if not seed.startswith("s"):
            raise ValueError
        return task, weighting, int(seed[1:])
    except ValueError:
        raise SweepError(f"{name} is not a sweep run name (<task>_<weighting>_s<seed>)") from None


def collect(sweep: Path) -> list[RunResult]:
    """The finished runs of a sweep folder (those with a final evaluation), in name order."""
    sweep = Path(sweep)
    if not (sweep / "sweep.toml").is_file():
        raise SweepError(f"{sweep} is not a sweep folder (no sweep.toml)")
    out = []
    for d in sorted((sweep / "runs").iterdir() if (sweep / "runs").is_dir() else []):
        if not (d / FINAL_EVAL).is_file():
            continue
        task, weighting, seed = parse_run_name(d.name)
        try:
            final = json.loads((d / FINAL_EVAL).read_text())
            walking = json.loads((d / "walking.json").read_text()) if (d / "walking.json").exists() else {}
        except (OSError, ValueError, KeyError) as e:
            raise SweepError(f"{d}: damaged run files ({e})") from None
        out.append(RunResult(d.name, task, weighting, seed, read_progress(d), final, walking.get("time_to_walk"), d,
                             stable=walking.get("stable_walk")))
    if not out:
        raise SweepError(f"{sweep} has no finished run yet (see gaitref sweep status {sweep})")
    return out


def _order(weighting: str) -> tuple[int, str]:
    """Sort key of weightings: the paper's order, then the others by name."""
    return (STRATEGIES.index(weighting) if weighting in STRATEGIES else len(STRATEGIES), weighting)


def stable_walks(results: list[RunResult], task: str, weighting: str) -> dict[int, float | None]:
    """Seed -> samples to the first stable walk (None: no stable walk) of every run of ``task`` and ``weighting``."""
    return {r.seed: (r.stable["samples"] if r.stable else None) for r in sorted(results, key=lambda r: r.seed)
            if r.task == task and r.weighting == weighting}


def _walk_rank(walks: dict[int, float | None]) -> tuple[float, float]:
    """Larger is better: the share of seeds that walk stably, then minus their mean samples to it."""
    got = [v for v in walks.values() if v is not None]
    return len(got) / len(walks), -(sum(got) / len(got)) if got else -math.inf


def _walk_compare(ada: dict[int, float | None], dm: dict[int, float | None]) -> int | None:
    """+1 if Ada walks stably on more of its seeds, or on the same share sooner on every seed both walk on; -1 the
    other way round; 0 a tie (each sooner on some seed); None if neither walks stably on any seed."""
    a, d = _walk_rank(ada)[0], _walk_rank(dm)[0]
    if a == d == 0:
        return None
    if a != d:
        return 1 if a > d else -1
    both = [(ada[s], dm[s]) for s in ada if s in dm and ada[s] is not None and dm[s] is not None]
    if both and all(x < y for x, y in both):
        return 1
    if both and all(y < x for x, y in both):
        return -1
    return 0


def _walks_text(walks: dict[int, float | None]) -> str:
    return "/".join(f"{v / 1e6:.2f} M" if v is not None else "no" for v in walks.values()) + \
        f" (seed{'s' if len(walks) > 1 else ''} {'/'.join(str(s) for s in walks)})"


def _fmt(v: float, spec: str) -> str:
    return "n/a" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def table(results: list[RunResult]) -> str:
    """The Markdown table: one row per run."""
    head = ("| run | walks at (samples / wall) | walks stably at | run wall time "
            "| Performance best / final | Imitation final "
            "| achieved vx, vy, wz | falls | steps/s (ref) | clearance mm | double support | imitation RMS rad "
            "| mean abs torque N m | power W (CoT) | L/R stance asymmetry |")
    rows = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in sorted(results, key=lambda r: (r.task, _order(r.weighting), r.seed)):
        e = r.final_eval
        walk = (f"{r.walked['samples'] / 1e6:.2f} M / {r.walked['wall_s']:.0f} s" if r.walked else "did not walk")
        stable = f"{r.stable['samples'] / 1e6:.2f} M / {r.stable['wall_s']:.0f} s" if r.stable else "-"
        a = e["achieved"]
        slow = r.disturbed_s()
        wall = f"{r.progress['wall_s'][-1] / 60:.1f} min" + (f" ({slow:.0f} s slowed)" if slow > 5 else "")
        rows.append(
            f"| {r.name} | {walk} | {stable} | {wall} | {r.best('performance'):.3f} / {r.final('performance'):.3f} "
            f"| {r.final('imitation'):.3f} | {a[0]:+.2f}, {a[1]:+.2f}, {a[2]:+.2f} | {e['falls']}/{e['envs']} "
            f"| {e['step_frequency_hz']:.2f} ({e['reference_step_frequency_hz']:.2f}) "
            f"| {e['swing_clearance_m'] * 1000:.0f} | {e['double_support_fraction'] * 100:.0f} % "
            f"| {_fmt(e['imitation_rms_rad'], '.3f')} | {e['mean_abs_torque_nm']:.2f} "
            f"| {_fmt(e.get('mechanical_power_w', math.nan), '.1f')} "
            f"({_fmt(e.get('cost_of_transport', math.nan), '.2f')}) "
            f"| {_fmt(e.get('stance_asymmetry', math.nan), '.3f')} |")
    return "\n".join(rows)


def _by(results: list[RunResult], task: str, weighting: str, seed: int | None = None) -> RunResult | None:
    """The run of ``task`` and ``weighting`` with ``seed`` (default: its lowest seed), or None."""
    found = [r for r in results if r.task == task and r.weighting == weighting and (seed is None or r.seed == seed)]
    return min(found, key=lambda r: r.seed) if found else None


def plot_curves(results: list[RunResult], tasks: tuple[str, ...], out: Path, title: str) -> Path:
    """Performance (top) and Imitation (bottom) vs samples, one panel per task, one line per strategy."""
    from gaitref.plotting import _pyplot, save_figure

    plt = _pyplot()
    fig, axes = plt.subplots(2, len(tasks), figsize=(4.3 * len(tasks), 7), squeeze=False)
    colors = dict(zip(STRATEGIES, ("C0", "C1", "C2", "C3", "C7"), strict=True))
    for j, task in enumerate(tasks):
        for w in sorted({r.weighting for r in results}, key=_order):
            for r in results:
                if r.weighting != w or r.task != (NI_OF.get(task, task) if w == "ni" else task):
                    continue
                x = [s / 1e6 for s in r.samples]
                first = _by(results, r.task, w) is r
                ls = "-" if first else "--"
                label = LABELS.get(w, w) + ("" if first else f" (seed {r.seed})")
                for i, key in enumerate(("performance", "imitation")):
                    axes[i, j].plot(x, r.progress[key], ls, color=colors.get(w), lw=1.2, label=label)
                if r.walked:
                    axes[0, j].axvline(r.walked["samples"] / 1e6, color=colors.get(w, "k"), ls=":", lw=0.8)
        axes[0, j].set_title(f"task {task}" + (" (= 2.1)" if task == "1.2" and title.endswith("2") else ""))
        axes[0, j].axhline(0.5, color="k", ls=":", lw=0.8)
        for i, name in enumerate(("Performance", "Imitation")):
            axes[i, j].set_ylabel(name)
            axes[i, j].set_xlabel("samples [millions]")
            axes[i, j].grid(alpha=0.3)
        axes[0, j].legend(fontsize=7)
    fig.suptitle(title + " (dotted vertical lines: first confirmed walk)")
    fig.tight_layout()
    return save_figure(fig, out)


def plot_weights(results: list[RunResult], out: Path, tasks: tuple[str, ...]) -> Path:
    """Fig. 8: mean per-step r^P, r^I and w^P over training of the Ada runs of ``tasks``."""
    from gaitref.plotting import _pyplot, save_figure

    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    for task in tasks:
        r = _by(results, task, "ada")
        if r is None:
            continue
        x = [s / 1e6 for s in r.samples]
        for ax, key in zip(axes, ("performance_step", "imitation_step", "omega_mean"), strict=True):
            ax.plot(x, r.progress[key], lw=1.2, label=f"task {task}")
    for ax, name in zip(axes, ("(a) mean performance reward $r^P$ / dt", "(b) mean imitation reward $r^I$ / dt",
                               "(c) mean $\\omega^P$"), strict=True):
        ax.set_title(name)
        ax.set_xlabel("samples [millions]")
        ax.grid(alpha=0.3)
        if ax.lines:
            ax.legend(fontsize=8)
    fig.tight_layout()
    return save_figure(fig, out)


def filmstrip_frames(run: RunResult, *, count: int = 6, start_s: float = 2.0, every_s: float = 0.2,
                     size_px: int = 200) -> list[Any]:
    """``count`` rendered frames of the run's deterministic policy (one robot, from the reference state),
    every ``every_s`` from ``start_s`` on, from the scene's tracking camera."""
    import mujoco

    from gaitref.authoring import reference
    from gaitref.simulation.video import VideoRecorder
    from rl.evaluation.policy import evaluate

    cfg = json.loads((run.path / "config.json").read_text())
    from gaitref.deploy.policy_file import trained_robot_spec

    ref, robot = reference.load_with_robot(cfg["reference_path"], trained_robot_spec(cfg))
    frames: list[Any] = []
    recorder: VideoRecorder | None = None
    first = None

    def cb(env, k: int) -> None:  # noqa: ANN001
        nonlocal recorder, first
        if recorder is None:
            recorder = VideoRecorder(env.model, run.path / "unused.mp4", env.dt, width=size_px, height=size_px,
                                     fps=max(1, round(1.0 / every_s)))
            first = int(round(start_s / env.dt))
        if k >= first and len(recorder.frames) < count:
            data = env.batch.get_data(0)
            mujoco.mj_forward(env.model, data)
            recorder(env.model, data, k - first)

    evaluate(robot, ref, run.path, start_s + count * every_s + 0.1, envs=1, frame_callback=cb)
    if recorder is not None:
        frames = recorder.finish()
    return frames


def plot_filmstrip(rows: list[tuple[str, list[Any]]], out: Path, title: str) -> Path:
    """One row of frames per (label, frames)."""
    import numpy as np

    from gaitref.plotting import _pyplot, save_figure

    plt = _pyplot()
    fig, axes = plt.subplots(len(rows), 1, figsize=(12, 2.2 * len(rows)), squeeze=False)
    for ax, (label, frames) in zip(axes[:, 0], rows, strict=True):
        if frames:
            gap = np.full((frames[0].shape[0], 4, 3), 255, dtype=frames[0].dtype)
            ax.imshow(np.concatenate([x for f in frames for x in (f, gap)][:-1], axis=1))
        ax.set_ylabel(label, rotation=0, ha="right", va="center", fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.suptitle(title)
    fig.tight_layout()
    return save_figure(fig, out)


@dataclass(frozen=True)
class Claim:
    """One of the paper's claims and what this sweep says about it."""

    text: str
    verdict: str  # "holds", "does not hold" or "inconclusive"
    evidence: str


def _seed_noise(results: list[RunResult]) -> float:
    """The largest |final Performance(seed 1) - (seed 2)| over runs that have both (0 if none)."""
    gaps = []
    for r in results:
        if r.seed == 1:
            other = _by(results, r.task, r.weighting, 2)
            if other is not None:
                gaps.append(abs(r.final("performance") - other.final("performance")))
    return max(gaps, default=0.0)


def _off_reference_gait(e: dict[str, Any]) -> bool:
    """Whether a final evaluation falls, or steps far from the reference's rhythm (30 %) or clearance (half)."""
    f_ref = e["reference_step_frequency_hz"]
    return bool(e["falls"] > 0 or abs(e["step_frequency_hz"] - f_ref) > 0.3 * f_ref
                or e["swing_clearance_m"] < 0.5 * e["reference_swing_height_m"])


def claims(results: list[RunResult], *, until_walks: bool = False) -> list[Claim]:
    """The paper's claims, each judged on this sweep's seed-1 runs (seed 2 gives the noise margin).

    ``until_walks``: the runs stopped at their first stable walk, so their final Performances come from different
    sample counts; the best fixed weight of a task is then the one that walks stably first (more seeds, then fewer
    samples), not the one with the highest final Performance."""
    out = []
    seed_noise = _seed_noise(results)
    noise = max(seed_noise, MIN_MARGIN)
    tasks = sorted({r.task for r in results if r.weighting == "ada" and r.seed == 1})
    wins, losses, close, detail = 0, 0, 0, []
    best_dm = {}
    for t in tasks:
        ada = _by(results, t, "ada")
        dms = [r for w in ("dm0.2", "dm0.5", "dm0.8") if (r := _by(results, t, w))]
        if ada is None or not dms:
            continue
        best = max(dms, key=lambda r: r.final("performance"))
        best_dm[t] = best.weighting
        diff = ada.final("performance") - best.final("performance")
        detail.append(f"{t}: Ada {ada.final('performance'):.3f} vs {LABELS[best.weighting]} "
                      f"{best.final('performance'):.3f}")
        if abs(diff) <= noise:
            close += 1
        elif diff > 0:
            wins += 1
        else:
            losses += 1
    n = wins + losses + close
    if n:
        verdict = ("inconclusive" if n < MIN_TASKS else "holds" if wins > n / 2 and losses == 0
                   else "does not hold" if losses > n / 2 else "inconclusive")
        out.append(Claim(
            "AdaMimic outperforms the DeepMimic formulation (final Performance, against the best fixed weight "
            "of each task)", verdict,
            f"Ada ahead on {wins}, behind on {losses}, within the margin ({noise:.3f}: the larger of the seed noise "
            f"{seed_noise:.3f} and {MIN_MARGIN}) on {close} of {n} tasks; "
            + "; ".join(detail)))
    walk_detail, ada_better, dm_better, compared, walk_best = [], 0, 0, 0, {}
    for t in tasks:
        ada = stable_walks(results, t, "ada")
        dms = {w: got for w in ("dm0.2", "dm0.5", "dm0.8") if (got := stable_walks(results, t, w))}
        if not ada or not dms:
            continue
        best = max(dms, key=lambda w: _walk_rank(dms[w]))
        if _walk_rank(dms[best])[0] > 0:
            walk_best[t] = best
        verdict = _walk_compare(ada, dms[best])
        if verdict is None:  # no run of either walks stably: nothing to compare
            walk_detail.append(f"{t}: no stable walk (Ada {_walks_text(ada)})")
            continue
        compared += 1
        ada_better += verdict > 0
        dm_better += verdict < 0
        walk_detail.append(f"{t}: Ada {_walks_text(ada)}; " + ", ".join(
            f"{LABELS[w]} {_walks_text(got)}" for w, got in dms.items()))
    if compared:
        out.append(Claim(
            "Adaptive weighting learns to walk where fixed weights struggle (the first stable walk against the best "
            "fixed weight's: more seeds walking, or sooner on every seed; sooner on some seeds only is a tie)",
            "inconclusive" if compared < MIN_TASKS else "holds" if ada_better > compared / 2 and dm_better == 0 else
            "does not hold" if dm_better > compared / 2 else "inconclusive",
            f"Ada walks first on {ada_better}, a fixed weight first on {dm_better}, tied on "
            f"{compared - ada_better - dm_better} of {compared} tasks; "
            + "; ".join(walk_detail)))
    best_of, by = ((walk_best, "the first stable walk; tasks where none walks stably are left out") if until_walks
                   else (best_dm, "final Performance"))
    if len(best_of) >= 2:
        out.append(Claim(
            "The best DeepMimic weight changes with the reference and target (Ada needs no such tuning)",
            "holds" if len(set(best_of.values())) > 1 else "does not hold",
            f"best fixed weight per task (by {by}): " + ", ".join(f"{t} {LABELS[w]}" for t, w in best_of.items())))
    ni_detail, unreasonable, ni_n, ada_off = [], 0, 0, []
    for t in ("1.1", "1.2", "1.3"):
        ni, ada = _by(results, t, "ni"), _by(results, t, "ada")
        if ni is None or ada is None:
            continue
        e, ea = ni.final_eval, ada.final_eval
        if _off_reference_gait(ea):  # Ada steps off the rhythm too: the task says nothing of what imitation buys
            ada_off.append(t)
        else:
            ni_n += 1
            unreasonable += _off_reference_gait(e)
        ni_detail.append(f"{t}: NI {e['step_frequency_hz']:.1f} steps/s, {e['swing_clearance_m'] * 1000:.0f} mm, "
                         f"imitation RMS {e['imitation_rms_rad']:.2f} rad, {e['falls']} falls (Ada "
                         f"{ea['step_frequency_hz']:.1f}, {ea['swing_clearance_m'] * 1000:.0f} mm, "
                         f"{ea['imitation_rms_rad']:.2f} rad)")
    if ni_detail:
        out.append(Claim(
            "Without imitation (NI) the robot does not learn a reasonable gait (step rhythm or clearance far "
            "from the reference's, or falls)",
            "inconclusive" if not ni_n else "holds" if unreasonable == ni_n else "does not hold" if unreasonable == 0
            else "inconclusive",
            f"{unreasonable} of {ni_n} NI policies step off the reference's rhythm/clearance or fall where Ada's "
            "does not" + (f" (left out: {', '.join(ada_off)}, where Ada's policy steps off it too)" if ada_off else "")
            + "; " + "; ".join(ni_detail)))
    fig8 = []
    for t in ("1.1", "2.2"):
        r = _by(results, t, "ada")
        if r is None:
            continue
        w, im = r.progress["omega_mean"], r.progress["imitation_step"]
        k = max(1, len(w) // 10)
        early, late = sum(w[:k]) / k, sum(w[-k:]) / k
        peak = max(im)
        fig8.append((t, early < 0.5 and early < late, sum(im[-k:]) / k < 0.9 * peak, early, late, peak,
                     sum(im[-k:]) / k))
    if fig8:
        ok = all(a and b for _, a, b, *_ in fig8)
        out.append(Claim(
            "Imitation is encouraged first (low w^P); as the performance reward grows, w^P rises and the "
            "imitation reward slowly decreases (Fig. 8)",
            "holds" if ok else "does not hold" if not any(a for _, a, *_ in fig8) else "inconclusive",
            "; ".join(f"{t}: mean w^P {e:.2f} in the first tenth -> {la:.2f} in the last; r^I peak {p:.3f} -> "
                      f"{f:.3f}" for t, _, _, e, la, p, f in fig8)))
    hi = [r for r in results if r.final("performance") > 0.5]
    if hi:
        from gaitref.criterion import WalkCriterion

        c = WalkCriterion()
        on = [r for r in hi if all(abs(a - t) <= tol for a, t, tol in zip(
            r.final_eval["achieved"], r.final_eval["target"],
            (c.velocity_tol(r.final_eval["target"][0]), c.velocity_tol(r.final_eval["target"][1]),
             c.yaw_rate_tol(r.final_eval["target"][2])),
            strict=True))]
        out.append(Claim(
            "A Performance above 0.5 means the robot is going to achieve the target",
            "holds" if len(on) == len(hi) else "does not hold" if len(on) < len(hi) / 2 else "inconclusive",
            f"{len(on)} of {len(hi)} runs with final Performance > 0.5 track the target within the walking "
            f"criterion's velocity tolerances in their final evaluation ({', '.join(r.name for r in hi)})"))
    return out


def write_report(sweep: str | Path, out: str | Path, *, filmstrips: bool = True) -> list[Path]:
    """Write ``reproduction.md`` and its figures for the sweep folder into ``out``; returns the files written."""
    sweep, out = Path(sweep), Path(out)
    results = collect(sweep)
    spec = read_sweep(sweep / "sweep.toml")
    out.mkdir(parents=True, exist_ok=True)
    written = []
    tasks_all = sorted({r.task for r in results})
    groups = [(key, tuple(t for t in tasks if t in tasks_all)) for key, tasks in FIGURES.items()]
    covered = {t for _, tasks in groups for t in tasks}
    groups.append(("other", tuple(t for t in tasks_all if t not in covered)))
    for key, tasks in groups:
        if tasks:
            written.append(plot_curves(results, tasks, out / f"reproduction_curves_{key}.png",
                                       f"Learning curves, tasks {key + '.x' if key in FIGURES else ', '.join(tasks)}"))
    ada_tasks = [t for t in tasks_all if _by(results, t, "ada")]
    if ada_tasks:
        fig8 = tuple(t for t in ("1.1", "2.2") if t in ada_tasks) or tuple(ada_tasks)
        written.append(plot_weights(results, out / "reproduction_weights.png", fig8))
    if filmstrips:
        for w in ("ada", "ni"):
            rows = [(f"task {t}", filmstrip_frames(r)) for t in tasks_all if (r := _by(results, t, w))]
            if rows:
                written.append(plot_filmstrip(rows, out / f"reproduction_filmstrip_{w}.png",
                                              f"{LABELS[w]} gaits, deterministic policy, every 0.2 s"))
    md = markdown(spec, results, [p.name for p in written], _relative(sweep, out))
    from gaitref.atomic import write_text_atomic

    written.append(write_text_atomic(out / "reproduction.md", md))
    return written


def _relative(sweep: Path, out: Path) -> str:
    """The sweep folder as the report names it: relative to the report's folder (a committed report names its
    committed data), or as given where no relative path exists (another drive)."""
    try:
        return Path(os.path.relpath(sweep.resolve(), out.resolve())).as_posix()
    except ValueError:  # another drive (Windows)
        return sweep.as_posix()


def _has_minutes(spec: Any) -> bool:
    """Whether a wall-time limit (the sweep's or a task's) may have ended the runs before their samples."""
    return bool(spec.minutes or any(r.task.minutes for r in spec.runs))


def _settings_lines(spec: Any) -> list[str]:
    """The sweep's ``[train]`` settings over the preset and the tasks' own minutes, a line per task that has
    any (none: no lines)."""
    lines = []
    tasks = {r.task.name: r.task for r in spec.runs if r.task.options or r.task.minutes}  # (Task: not hashable)
    for task in (tasks[n] for n in sorted(tasks)):
        parts = [f"at most {task.minutes:g} min per run"] if task.minutes else []
        for k, v in task.options:
            if k == "reward_groups":
                parts += [f"rewards.{g} {json.dumps(terms, separators=(', ', ' '))}" for g, terms in v.items()]
            else:
                parts.append(f"{k} {v}")
        lines.append(f"- Task {task.name}: " + ", ".join(parts))
    return ["Settings of the tasks over the preset (the sweep file's `[train]` tables and `minutes`):", "", *lines,
            ""] if lines else []


def _preset_lines(preset: str) -> list[str]:
    """The report's lines on the sweep's preset: its training settings and what NI means under it (the paper
    preset's figures read from :func:`rl.presets.paper_config`, so the text follows the preset)."""
    if preset != "paper":
        return [
            f"- **Training settings.** The `{preset}` preset (`docs/training.md` lists its differences from the "
            "paper's: residual actions around the reference, rhythm reward terms, smaller networks, 1024 x 24 "
            "samples per iteration); the weighting strategies themselves are the paper's Eqs. 2 and 6.",
            "- **What NI means here.** The weightings change only w^P of Eq. 2. Under the `default` preset the "
            "policy's actions are residuals on the reference's joint positions and r^O keeps a fixed-weight "
            "contact-rhythm term, so even NI (w^P = 1, no r^I) starts from the reference's motion and is paid for its "
            "stance pattern: it is not the paper's reference-free NI, whose unreasonable gaits the `paper` preset "
            "(actions around the nominal posture, Table 3 only) would show.",
        ]
    from rl.presets import paper_config

    c = paper_config()
    return [
        "- **Training settings.** The `paper` preset: Table 3's rewards and Eqs. 2, 4 and 6, actions around the "
        f"{c.env.action_offset} posture, legged_gym's PPO (KL target {c.ppo.desired_kl:g}, entropy "
        f"{c.ppo.entropy_coef:g}, initial action std {c.ppo.init_noise_std:.1f}) with networks "
        f"{'-'.join(map(str, c.ppo.actor_hidden))} instead of 512-256-128 and {c.env.num_envs} x "
        f"{c.ppo.num_steps_per_env} samples per iteration, MuJoCo's {c.env.solver.capitalize()} solver.",
        "- **NI** is the paper's: no r^I, actions around the nominal posture.",
    ]


def markdown(spec: Any, results: list[RunResult], figures: list[str], sweep: str) -> str:
    """The text of ``reproduction.md``; ``sweep`` names the sweep folder it reports."""
    per_it = results[0].samples[0] if results[0].samples else 0
    wall = [r.progress["wall_s"][-1] for r in results]
    used = [r.samples[-1] for r in results if r.samples] or [0.0]
    lines = [
        "# Reproducing the paper's experiments",
        "",
        f"Generated by `gaitref sweep report` from the run folders of the sweep in `{sweep}` (relative to this "
        "file; its sweep file is the folder's `sweep.toml`); regenerate it rather than editing it.",
        "",
        f"Setting: robot {spec.robot}, `{spec.preset}` preset, {spec.samples:,} samples per run "
        f"({int(per_it):,} per iteration)" + (f" or {spec.minutes:g} min" if spec.minutes else
                                               " or its task's minutes" if _has_minutes(spec) else "") + ", "
        f"{'stopped at the first stable walk' if spec.until_walks else 'no early stop'}; "
        f"{len(results)} of the sweep's {len(spec.runs)} runs finished; wall time per run "
        f"{min(wall) / 60:.1f}-{max(wall) / 60:.1f} min (mean {sum(wall) / len(wall) / 60:.1f}), "
        f"{sum(wall) / 3600:.2f} h in all (\"slowed\": seconds of iterations that other work on the machine "
        "slowed, so that run's wall times are too long; its samples are not affected). Final evaluation of "
        "each policy: deterministic, 16 robots for 20 s "
        "from the reference state at random phases (`gaitref eval`'s). *Performance* and *Imitation* are the "
        "paper's curves: mean episode sums of r^P and r^I; final = mean of the last "
        f"{FINAL_WINDOW} iterations.",
        "",
        *_settings_lines(spec),
        "## Runs",
        "",
        table(results),
        "",
        "## The paper's claims",
        "",
    ]
    for c in claims(results, until_walks=spec.until_walks):
        lines += [f"- **{c.text}**: **{c.verdict}**. {c.evidence}.", ""]
    if spec.until_walks:
        lines += ["Each run stopped at its first stable walk (or its minutes), so the Performance claims compare "
                  "runs at different sample counts; the walking claim is the one such a sweep measures.", ""]
    lines += [
        "## Differences from the paper's setting",
        "",
        "- **Budget.** The paper trains 1000 iterations of 4096 robots x 96 steps (393 M samples) per run on a GPU; "
        + (f"here each run had at most {spec.samples / 1e6:.1f} M samples or its minutes and used "
           f"{min(used) / 1e6:.1f}-{max(used) / 1e6:.1f} M ({max(used) / 393.216e6 * 100:.1f} % of that at most)"
           if _has_minutes(spec) else
           f"here each run has {spec.samples / 1e6:.1f} M samples ({spec.samples / 393.216e6 * 100:.1f} % of that)")
        + " on a 2-core CPU, so the claims are judged early in learning, where the paper's curves are still rising.",
        "- **Simulator and model.** MuJoCo (`mujoco.batch`, 5 ms physics, 4 solver iterations) instead of Isaac "
        "Gym; MOS modelled from published specs (gaitref's model 0.3: the legs collide with each other, servo "
        "torque-speed envelopes), not the authors' URDF.",
        *_preset_lines(spec.preset),
        "- **Walks.** Time-to-walk uses gaitref's walking criterion (`docs/training.md`): velocity within "
        "tolerance, no falls, the reference's step rhythm and clearance; the paper judges by Performance > 0.5.",
        "",
        "## Figures",
        "",
    ]
    captions = {
        "reproduction_curves_1.png": "Tasks 1.1-1.3 (same reference, different targets), like the paper's Fig. 6.",
        "reproduction_curves_2.png": "Tasks 2.1-2.3 (different references, same target), like the paper's Fig. 7.",
        "reproduction_curves_other.png": "The sweep's other tasks.",
        "reproduction_weights.png": "Mean per-step r^P, r^I and w^P of Ada on tasks 1.1 and 2.2, like Fig. 8.",
        "reproduction_filmstrip_ada.png": "Ada gaits (Fig. 6 of the paper's snapshots).",
        "reproduction_filmstrip_ni.png": "NI gaits (the paper's Fig. 5).",
    }
    for f in figures:
        lines += [f"![{f}]({f})", "", captions.get(f, ""), ""]
    return "\n".join(lines).rstrip() + "\n"

