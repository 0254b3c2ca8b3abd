"""Sweeps: a grid of (reference, target, weighting, seed) training runs under one folder.

A sweep is described by a small TOML file (``examples/paper_grid.toml`` is the paper's grid)::

    robot = "mos"              # built-in name or spec path
    preset = "default"         # training preset (rl.presets)
    samples = 4_000_000        # budget per run, in environment steps (rounded up to whole iterations)
    minutes = 30               # optional: also stop a run after this wall time
    until_walks = false        # optional: stop a run at its first confirmed walk
    seeds = [1]                # default seeds of every task
    threads = 0                # optional: threads per run (0: all cores; with Ray: 2)
    eval_seconds = 10.0        # optional: length of the periodic walking evaluation [s] (the preset's)
    final_eval_seconds = 20.0  # optional: length of each run's final evaluation [s]

    [train]                    # optional: gaitref train's settings for every run (TRAIN_KEYS)
    desired_kl = 0.06
    final_noise_std = 0.15
    noise_decay_samples = [5_000_000, 8_000_000]
    [train.rewards.performance]   # reward groups, as in a --rewards file (each replaces the preset's group)
    lin_vel = 0.5

    [references.vx0_4]         # made by `gaitref make` into SWEEP/references/vx0_4.npz ...
    vx = 0.4
    [references.mine]          # ... or an existing file
    file = "refs/mine.npz"

    [tasks."1.1"]
    reference = "vx0_4"
    target = [0.4, 0.0, 0.0]
    weightings = ["ada", "dm0.2", "dm0.5", "dm0.8", "ni"]
    seeds = [1]                # optional, overrides the top-level seeds
    minutes = 20               # optional, overrides the top-level minutes
    [tasks."1.1".train]        # optional: this task's settings over the sweep's [train] (key by key;
    clock = "steered"          # reward groups group by group)

    [[extra]]                  # more runs of a task, after the grid
    task = "1.1"
    weighting = "best-dm"      # a weighting, or the dm* weighting with the best Performance on the task
    seeds = [2]

Sweep folder::

    SWEEP/sweep.toml                     the spec it was started from (a resume must match it)
    SWEEP/references/<name>.npz          references the sweep made
    SWEEP/runs/<task>_<weighting>_s<seed>/   ordinary `gaitref train` run folders, plus
        final_eval.json                  the deterministic evaluation of the final policy (marks it done)

Runs run one after another in this process (the default), or as Ray tasks on a cluster
(:func:`run_sweep` with ``ray``; Ray is the optional ``sweep`` extra, imported only then). Either
way a sweep resumes: finished runs are skipped, an interrupted one resumes from its newest
checkpoint for the rest of its budget, and a run folder without a checkpoint starts over.
"""

from __future__ import annotations

import fnmatch
import json
import math
import os
import re
import shutil
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from gaitref.defaults import VERDICT_SECONDS
from gaitref.errors import GaitrefError
from gaitref.validate import is_number

#: Seconds of the deterministic evaluation of each finished run (as ``gaitref eval``'s default).
FINAL_EVAL_SECONDS = VERDICT_SECONDS
FINAL_EVAL = "final_eval.json"
REFERENCE_KEYS = ("vx", "vy", "wz", "period", "double_support", "swing_height", "body_height", "foot_spacing",
                  "cycles")
TOP_KEYS = ("robot", "preset", "samples", "minutes", "until_walks", "seeds", "threads", "envs", "steps",
            "eval_interval", "save_interval", "hidden", "references", "tasks", "extra", "eval_seconds",
            "final_eval_seconds", "train")
TASK_KEYS = ("reference", "target", "weightings", "seeds", "minutes", "train")
#: Keys of a [train] table: ``gaitref train``'s settings that the sweep's own keys do not set (the
#: :class:`rl.presets.TrainOptions` fields of these names), and ``rewards``, a table of reward groups.
TRAIN_KEYS = ("desired_kl", "final_noise_std", "noise_decay_samples", "entropy_coef", "num_learning_epochs",
              "num_mini_batches", "symmetry", "bf16", "cadence", "action_offset", "clock", "clock_rate_range",
              "clock_gain", "clock_starts", "target_curriculum", "target_curriculum_lead",
              "target_curriculum_max_falls", "episode_s", "rewards")
_PAIRS = ("noise_decay_samples", "clock_rate_range")  # given as TOML lists, TrainOptions takes tuples
EXTRA_KEYS = ("task", "weighting", "seeds")
BEST_DM = "best-dm"
_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*")


class SweepError(GaitrefError):
    """A sweep spec or folder that cannot be used."""


@dataclass(frozen=True)
class Task:
    """A reference and the target to learn from it."""

    name: str
    reference: str
    target: tuple[float, float, float]
    #: :class:`rl.presets.TrainOptions` fields set by the sweep's and the task's [train] tables (``rewards``
    #: as ``reward_groups``), in the order given
    options: tuple[tuple[str, Any], ...] = ()
    minutes: float | None = None  # the task's wall-time limit per run [min]; None: the sweep's


@dataclass(frozen=True)
class RunSpec:
    """One training run of a sweep; ``weighting`` may be :data:`BEST_DM` until it is resolved."""

    task: Task
    weighting: str
    seed: int

    @property
    def name(self) -> str:
        return f"{self.task.name}_{self.weighting}_s{self.seed}"


@dataclass(frozen=True)
class SweepSpec:
    """A parsed sweep file (see the module docstring)."""

    robot: str
    preset: str
    samples: int
    minutes: float | None
    until_walks: bool
    threads: int
    envs: int | None
    steps: int | None
    eval_interval: int | None
    save_interval: int | None
    hidden: tuple[int, ...] | None
    eval_seconds: float | None  # the periodic evaluation's length [s]; None: the preset's
    final_eval_seconds: float  # the final evaluation's length [s]
    references: dict[str, dict[str, Any]]
    runs: tuple[RunSpec, ...]
    text: str  # the file as given (stored in the sweep folder)
    base_dir: Path  # relative reference files are resolved from here


def _unknown(where: str, d: dict[str, Any], known: tuple[str, ...]) -> list[str]:
    return [f"{where}: unknown key {k!r} (known: {', '.join(known)})" for k in d if k not in known]


def _int_list(where: str, v: Any) -> tuple[list[int], list[str]]:
    if not isinstance(v, list) or not v or not all(isinstance(s, int) and not isinstance(s, bool) and 0 <= s < 2**32
                                                   for s in v):
        return [], [f"{where} must be a non-empty list of seeds (whole numbers >= 0), got {v!r}"]
    return list(v), []


def _train_table(where: str, t: Any) -> tuple[dict[str, Any], list[str]]:
    """A [train] table as TrainOptions keyword arguments (lists of two as tuples, ``rewards`` as
    ``reward_groups``), and its problems; the values themselves are checked by :func:`_check_options`."""
    if t is None:
        return {}, []
    if not isinstance(t, dict):
        return {}, [f"{where} must be a table of gaitref train settings ({', '.join(TRAIN_KEYS)})"]
    out: dict[str, Any] = {}
    for k, v in t.items():
        if k not in TRAIN_KEYS:
            continue
        if k == "rewards":
            out["reward_groups"] = v
        else:
            out[k] = tuple(v) if k in _PAIRS and isinstance(v, list) else v
    return out, _unknown(where, t, TRAIN_KEYS)


def _check_options(where: str, preset: str, options: dict[str, Any]) -> list[str]:
    """The problems of a task's settings, as the config dataclasses find them (a clear message, not a
    failure in the middle of the sweep); TypeError/ValueError: a value of a kind a dataclass could not compare."""
    from rl.presets import TrainOptions, build_config

    try:
        build_config(preset, TrainOptions(**options))
    except (GaitrefError, TypeError, ValueError) as e:
        return [f"{where}: {e}"]
    return []


def _minutes(where: str, v: Any) -> tuple[float | None, list[str]]:
    """A ``minutes`` key (None: not given) and its problems."""
    if v is None:
        return None, []
    if not (is_number(v) and math.isfinite(v) and v > 0):
        return None, [f"{where} must be a number > 0 (got {v!r})"]
    return float(v), []


def parse_sweep(text: str, base_dir: Path, what: str = "sweep file") -> SweepSpec:
    """Parse and validate a sweep TOML document; every problem is listed in one :class:`SweepError`."""
    import tomllib

    from rl.presets import PRESETS
    from rl.rewards.weights import parse_weighting

    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise SweepError(f"{what} is not valid TOML: {e}") from None
    p = _unknown(what, raw, TOP_KEYS)
    robot = raw.get("robot", "mos")
    preset = raw.get("preset", "default")
    if not isinstance(robot, str):
        p.append(f"robot must be a name or a spec path (got {robot!r})")
    if preset not in PRESETS:
        p.append(f"preset must be one of {', '.join(PRESETS)} (got {preset!r})")
    samples = raw.get("samples")
    if not (isinstance(samples, int) and not isinstance(samples, bool) and 1 <= samples <= 10**11):
        p.append(f"samples (the budget of each run, environment steps) must be a whole number >= 1 (got {samples!r})")
    minutes, mp = _minutes("minutes", raw.get("minutes"))
    p += mp
    until_walks = raw.get("until_walks", False)
    if not isinstance(until_walks, bool):
        p.append(f"until_walks must be true or false (got {until_walks!r})")
    ints = {}
    for key, lo in (("threads", 0), ("envs", 1), ("steps", 1), ("eval_interval", 1), ("save_interval", 1)):
        v = raw.get(key)
        if v is not None and not (isinstance(v, int) and not isinstance(v, bool) and v >= lo):
            p.append(f"{key} must be a whole number >= {lo} (got {v!r})")
        ints[key] = v
    seconds = {}
    for key, default in (("eval_seconds", None), ("final_eval_seconds", FINAL_EVAL_SECONDS)):
        v = raw.get(key, default)
        if v is not None and not (is_number(v) and math.isfinite(v) and 0 < v <= 600):
            p.append(f"{key} must be a number of seconds in (0, 600] (got {v!r})")
        seconds[key] = v
    hidden = raw.get("hidden")
    if hidden is not None and not (isinstance(hidden, list) and hidden and
                                   all(isinstance(h, int) and not isinstance(h, bool) and h >= 1 for h in hidden)):
        p.append(f"hidden must be a list of layer sizes >= 1 (got {hidden!r})")
    seeds, sp = _int_list("seeds", raw.get("seeds", [1]))
    p += sp
    sweep_train, tp = _train_table("train", raw.get("train"))
    if not tp and preset in PRESETS:
        tp = _check_options("train", preset, sweep_train)
    p += tp
    train_ok = not tp and preset in PRESETS

    refs = raw.get("references", {})
    if not isinstance(refs, dict) or not refs:
        p.append("references: give at least one [references.<name>] table")
        refs = {}
    for name, r in refs.items():
        if not _NAME.fullmatch(name):
            p.append(f"references.{name}: a name of letters, digits, '.', '_' or '-'")
        if not isinstance(r, dict):
            p.append(f"references.{name} must be a table")
            continue
        if "file" in r:
            p += _unknown(f"references.{name}", r, ("file",))
            if not isinstance(r["file"], str):
                p.append(f"references.{name}.file must be a path")
        else:
            p += _unknown(f"references.{name}", r, REFERENCE_KEYS)
            p += [f"references.{name}.{k} must be a number (got {v!r})" for k, v in r.items()
                  if k in REFERENCE_KEYS and not is_number(v)]

    tasks: dict[str, Task] = {}
    runs: list[RunSpec] = []
    raw_tasks = raw.get("tasks", {})
    if not isinstance(raw_tasks, dict) or not raw_tasks:
        p.append("tasks: give at least one [tasks.<name>] table")
        raw_tasks = {}
    for name, t in raw_tasks.items():
        where = f"tasks.{name}"
        if not _NAME.fullmatch(name) or "_" in name:
            p.append(f"{where}: a name of letters, digits, '.' or '-' (no '_': it separates run names)")
        if not isinstance(t, dict):
            p.append(f"{where} must be a table")
            continue
        p += _unknown(where, t, TASK_KEYS)
        ref = t.get("reference")
        if ref not in refs:
            p.append(f"{where}.reference must name one of [references] ({', '.join(refs) or 'none'}), got {ref!r}")
        target = t.get("target")
        if not (isinstance(target, list) and len(target) == 3 and all(is_number(x) and math.isfinite(x)
                                                                       for x in target)):
            p.append(f"{where}.target must be [vx, vy, wz] (m/s, m/s, rad/s), got {target!r}")
            target = [0.0, 0.0, 0.0]
        task_minutes, mp = _minutes(f"{where}.minutes", t.get("minutes"))
        p += mp
        task_train, tp = _train_table(f"{where}.train", t.get("train"))
        p += tp
        options = {**sweep_train, **task_train}
        if isinstance(sweep_train.get("reward_groups"), dict) and isinstance(task_train.get("reward_groups"), dict):
            options["reward_groups"] = {**sweep_train["reward_groups"], **task_train["reward_groups"]}
        if task_train and train_ok and not tp:
            p += _check_options(f"{where}.train", preset, options)
        task = Task(name, str(ref), tuple(float(x) for x in target),  # type: ignore[arg-type]
                    tuple(options.items()), task_minutes)
        tasks[name] = task
        ws = t.get("weightings", ["ada"])
        if not isinstance(ws, list) or not ws or not all(isinstance(w, str) for w in ws):
            p.append(f"{where}.weightings must be a list of names, e.g. [\"ada\", \"dm0.5\"]")
            ws = []
        task_seeds, sp = _int_list(f"{where}.seeds", t.get("seeds", seeds))
        p += sp
        for w in ws:
            try:
                wname = parse_weighting(w).name
            except GaitrefError as e:
                p.append(f"{where}: {e}")
                continue
            runs += [RunSpec(task, wname, s) for s in task_seeds]
    extra = raw.get("extra", [])
    if not isinstance(extra, list):
        p.append("extra must be a list of [[extra]] tables")
        extra = []
    for i, e in enumerate(extra):
        where = f"extra[{i}]"
        if not isinstance(e, dict):
            p.append(f"{where} must be a table")
            continue
        p += _unknown(where, e, EXTRA_KEYS)
        task = tasks.get(e.get("task"))
        if task is None:
            p.append(f"{where}.task must name one of [tasks] ({', '.join(tasks) or 'none'}), got {e.get('task')!r}")
            continue
        w = e.get("weighting", "ada")
        if w != BEST_DM:
            try:
                w = parse_weighting(str(w)).name
            except GaitrefError as err:
                p.append(f"{where}: {err} (or {BEST_DM})")
                continue
        extra_seeds, sp = _int_list(f"{where}.seeds", e.get("seeds", seeds))
        p += sp
        runs += [RunSpec(task, w, s) for s in extra_seeds]
    names = [r.name for r in runs]
    p += [f"run {n} is listed twice" for n in sorted({n for n in names if names.count(n) > 1})]
    if p:
        raise SweepError(f"{what}: " + "; ".join(p))
    return SweepSpec(robot=robot, preset=preset, samples=samples, minutes=minutes, until_walks=until_walks,
                     threads=ints["threads"] or 0, envs=ints["envs"], steps=ints["steps"],
                     eval_interval=ints["eval_interval"], save_interval=ints["save_interval"],
                     hidden=tuple(hidden) if hidden else None, references=refs, runs=tuple(runs), text=text,
                     base_dir=base_dir, eval_seconds=seconds["eval_seconds"],
                     final_eval_seconds=seconds["final_eval_seconds"])


def read_sweep(path: str | Path) -> SweepSpec:
    """Read a sweep file (see :func:`parse_sweep`)."""
    from gaitref.validate import read_text_file

    path = Path(path)
    text = read_text_file(path, SweepError, "sweep file", ".toml file")
    return parse_sweep(text, path.resolve().parent, what=f"sweep file {path}")


def train_config(spec: SweepSpec, run: RunSpec, threads: int):  # noqa: ANN201  (rl.config.TrainConfig)
    """The :class:`rl.config.TrainConfig` of one run (:func:`rl.presets.build_config`): the preset, the sweep's
    overrides, the run's task (with its [train] settings), weighting and seed, and ``iterations`` enough for the
    sample budget."""
    from rl.presets import TrainOptions, build_config, preset_config

    base = preset_config(spec.preset)
    envs = spec.envs or base.env.num_envs
    steps = spec.steps or base.ppo.num_steps_per_env
    return build_config(spec.preset, TrainOptions(
        **dict(run.task.options), target=run.task.target, weighting=run.weighting, threads=threads, num_envs=spec.envs,
        num_steps_per_env=spec.steps, hidden=spec.hidden, seed=run.seed,
        iterations=max(1, math.ceil(spec.samples / (envs * steps))), eval_interval=spec.eval_interval,
        eval_seconds=spec.eval_seconds, save_interval=spec.save_interval or min(base.save_interval, 20)))


def reference_path(spec: SweepSpec, folder: Path, name: str) -> Path:
    """Where reference ``name`` of the sweep is read from."""
    r = spec.references[name]
    if "file" in r:
        p = Path(r["file"])
        return p if p.is_absolute() else spec.base_dir / p
    return folder / "references" / f"{name}.npz"


def make_references(spec: SweepSpec, folder: Path, say: Callable[[str], None]) -> None:
    """Make every reference the sweep describes by parameters (skipping those already made); check the files."""
    from gaitref.authoring import reference
    from gaitref.authoring.gait import GaitParams
    from gaitref.robot import load_robot

    robot = None
    for name, r in spec.references.items():
        path = reference_path(spec, folder, name)
        if "file" in r or path.exists():
            reference.load(path)  # a clear error now, not in the middle of the sweep
            continue
        robot = robot or load_robot(spec.robot)
        args = {("step_period" if k == "period" else k): v for k, v in r.items()}
        if "cycles" in args:
            args["cycles"] = int(args["cycles"])
        ref = reference.make_reference(robot, GaitParams.for_robot(robot.spec.gait_defaults, **args))
        path.parent.mkdir(parents=True, exist_ok=True)
        reference.save(ref, path)
        say(f"made reference {name} ({path})")


def open_sweep(spec: SweepSpec, folder: Path) -> None:
    """Create the sweep folder, or check that an existing one was started from the same spec."""
    folder = Path(folder)
    stored = folder / "sweep.toml"
    if stored.exists():
        if stored.read_text() != spec.text:
            raise SweepError(f"{folder} was started from another sweep file ({stored} differs): resume it with "
                             "that file, or choose another --out")
        return
    if folder.exists() and (not folder.is_dir() or any(folder.iterdir())):
        raise SweepError(f"{folder} exists and is not a sweep folder (no sweep.toml): choose another --out")
    from gaitref.atomic import check_creatable_folder, write_text_atomic

    check_creatable_folder(folder, what="sweep folder")
    (folder / "runs").mkdir(parents=True, exist_ok=True)
    write_text_atomic(stored, spec.text)


def run_state(run_dir: Path) -> str:
    """``done`` (final evaluation written), ``trained`` (policy exported), ``partial`` (checkpoints), or ``new``."""
    from rl.runs.folder import checkpoints

    if (run_dir / FINAL_EVAL).exists():
        return "done"
    if (run_dir / "policy.json").exists():
        return "trained"
    if run_dir.is_dir() and checkpoints(run_dir):
        return "partial"
    return "new"


def best_performance(run_dir: Path) -> float:
    """The best mean episode Performance in a run's ``progress.csv`` (-inf if none)."""
    from rl.runs.curves import read_progress

    try:
        perf = read_progress(run_dir).get("performance", [])
    except GaitrefError:
        return -math.inf
    return max(perf, default=-math.inf)


def resolve(spec: SweepSpec, folder: Path, run: RunSpec) -> RunSpec:
    """``run`` with :data:`BEST_DM` replaced by the task's dm* weighting of best Performance among the
    sweep's finished runs of that task (an error if there is none yet)."""
    if run.weighting != BEST_DM:
        return run
    best, best_w = -math.inf, None
    for other in spec.runs:
        if other.task == run.task and other.weighting.startswith("dm") and other.weighting != BEST_DM:
            d = folder / "runs" / other.name
            if run_state(d) == "done" and (perf := best_performance(d)) > best:
                best, best_w = perf, other.weighting
    if best_w is None:
        raise SweepError(f"{run.name}: no finished dm* run of task {run.task.name} to pick the best weighting from")
    return replace(run, weighting=best_w)


def run_one(spec: SweepSpec, folder: Path, run: RunSpec, *, threads: int = 0,
            notify: Callable[[str], None] | None = None,
            on_iteration: Callable[[dict[str, float], int, int], bool | None] | None = None) -> dict[str, Any]:
    """Train (or resume, or finish) one run of the sweep and evaluate its final policy.

    Returns the run's summary: name, state before (:func:`run_state`), the final evaluation (a
    WalkReport dict) and the id of the process that ran it.
    """
    from gaitref.authoring import reference
    from rl.evaluation.policy import evaluate
    from rl.runs.export import export_checkpoint
    from rl.runs.folder import checkpoints
    from rl.training.loop import train

    say = notify or (lambda _t: None)
    run_dir = folder / "runs" / run.name
    before = run_state(run_dir)
    ref_path = reference_path(spec, folder, run.task.reference)
    ref, robot = reference.load_with_robot(ref_path, None if spec.robot in ("mos", "g1") else spec.robot)
    cfg = train_config(spec, run, threads)
    minutes = run.task.minutes or spec.minutes  # the task's wall-time limit, else the sweep's
    if before == "new":
        if run_dir.exists():
            shutil.rmtree(run_dir)  # a run killed before its first checkpoint: nothing to keep
        say(f"{run.name}: training {cfg.iterations} iterations")
        train(robot, ref, cfg, run_dir, reference_path=ref_path, on_iteration=on_iteration, notify=say,
              minutes=minutes, until_walks=spec.until_walks, threads=threads)
    elif before == "partial":
        last = checkpoints(run_dir)[0][0]
        left = cfg.iterations - (last + 1)
        walked = (run_dir / "walking.json").exists() and json.loads(
            (run_dir / "walking.json").read_text()).get("stable_walk") is not None
        if left > 0 and not (spec.until_walks and walked):
            say(f"{run.name}: resuming after iteration {last} for {left} more")
            from rl.config import TrainConfig
            from rl.runs.folder import load_run_config

            resumed = replace(TrainConfig.from_dict(load_run_config(run_dir)["train"]), iterations=left)
            train(robot, ref, resumed, run_dir, resume=True, reference_path=ref_path, on_iteration=on_iteration,
                  notify=say, minutes=minutes, until_walks=spec.until_walks, threads=threads)
        else:
            export_checkpoint(robot, ref, run_dir, threads=threads)
    if before != "done":
        rep = evaluate(robot, ref, run_dir, spec.final_eval_seconds)
        from gaitref.atomic import write_json_atomic

        write_json_atomic(run_dir / FINAL_EVAL, rep.to_dict())
        say(f"{run.name}: final evaluation: " + ("WALKS" if rep.walks else "does not walk: "
                                                  + "; ".join(rep.failed_checks)))
    final = json.loads((run_dir / FINAL_EVAL).read_text())
    return {"name": run.name, "before": before, "final_eval": final, "pid": os.getpid()}


def selected(spec: SweepSpec, only: str | None) -> list[RunSpec]:
    """The runs whose name matches the glob ``only`` (all without one); an error if none does."""
    runs = [r for r in spec.runs if only is None or fnmatch.fnmatchcase(r.name, only)]
    if not runs:
        raise SweepError(f"no run of the sweep matches {only!r} (runs: {', '.join(r.name for r in spec.runs)})")
    return runs


def run_sweep(spec: SweepSpec, folder: str | Path, *, only: str | None = None, ray: str | None = None,
              notify: Callable[[str], None] | None = None,
              on_iteration: Callable[[dict[str, float], int, int], bool | None] | None = None) -> list[dict[str, Any]]:
    """Run the sweep's runs (those matching ``only``) into ``folder``: one after another in this process,
    or with ``ray`` (``"local"``: a Ray instance on this machine; ``"auto"`` or ``host:port``: a cluster) as
    one Ray task per run, each with ``spec.threads`` threads (2 if 0). ``best-dm`` runs wait for their
    task's dm* runs. Returns the summaries of the runs, in the sweep's order."""
    from gaitref.atomic import new_folder

    folder = Path(folder)
    say = notify or (lambda _t: None)
    runs = selected(spec, only)
    with new_folder(folder, holds_work=_holds_runs):  # a sweep refused before its first run leaves no folder
        open_sweep(spec, folder)
        make_references(spec, folder, say)
        if ray is not None:
            return _run_with_ray(spec, folder, runs, ray, say)
        out = []
        for i, run in enumerate(runs):
            run = resolve(spec, folder, run)
            state = run_state(folder / "runs" / run.name)
            say(f"[{i + 1}/{len(runs)}] {run.name}: " + ("done, skipped" if state == "done" else state))
            out.append(run_one(spec, folder, run, threads=spec.threads, notify=say, on_iteration=on_iteration))
        return out


def _holds_runs(folder: Path) -> bool:
    """Whether a sweep folder holds a run with a checkpoint (work a failure must not remove)."""
    runs = folder / "runs"
    return runs.is_dir() and any(run_state(d) != "new" for d in runs.iterdir() if d.is_dir())


def _ray_task(spec_text: str, base_dir: str, folder: str, run: dict[str, Any], threads: int) -> dict[str, Any]:
    """One run on a Ray worker (the sweep folder must be on a filesystem the worker sees)."""
    os.environ.setdefault("OMP_NUM_THREADS", str(threads))
    spec = parse_sweep(spec_text, Path(base_dir))
    task = next(t.task for t in spec.runs if t.task.name == run["task"])
    return run_one(spec, Path(folder), RunSpec(task, run["weighting"], run["seed"]), threads=threads)


def _run_with_ray(spec: SweepSpec, folder: Path, runs: list[RunSpec], address: str,
                  say: Callable[[str], None]) -> list[dict[str, Any]]:
    try:
        import ray
    except ImportError:
        raise SweepError("--ray needs Ray: pip install 'gaitref[sweep]'") from None
    threads = spec.threads or 2
    if not ray.is_initialized():
        try:
            if address == "local":
                ray.init(include_dashboard=False, log_to_driver=False)
            else:
                ray.init(address=address, include_dashboard=False, log_to_driver=False)
        except (ConnectionError, RuntimeError, ValueError) as e:
            raise SweepError(f"cannot connect to Ray at {address!r}: {str(e).splitlines()[0]}") from None
    remote = ray.remote(num_cpus=threads)(_ray_task)
    args = (spec.text, str(spec.base_dir), str(folder.resolve()))

    def submit(batch: list[RunSpec]) -> dict[str, Any]:
        if not batch:
            return {}
        futures = {r.name: remote.remote(*args, {"task": r.task.name, "weighting": r.weighting, "seed": r.seed},
                                         threads) for r in batch}
        say(f"submitted {len(futures)} runs to Ray ({threads} CPUs each)")
        out, failed = {}, []
        for name, f in futures.items():  # wait for all, then report every failure at once
            try:
                out[name] = ray.get(f)
            except Exception as e:  # noqa: BLE001 - a run failed in its worker (RayTaskError wraps the cause)
                cause = getattr(e, "cause", None) or e
                failed.append(f"{name}: {' '.join(str(cause).split())[:300]}")
        if failed:
            raise SweepError(f"{len(failed)} of {len(futures)} Ray runs failed (the others are saved; run the "
                             f"sweep again to retry): " + "; ".join(failed))
        return out

    results = submit([r for r in runs if r.weighting != BEST_DM])
    results.update(submit([resolve(spec, folder, r) for r in runs if r.weighting == BEST_DM]))
    for name, res in results.items():
        say(f"{name}: {'WALKS' if res['final_eval']['walks'] else 'does not walk'}")
    order = [resolve(spec, folder, r).name for r in runs]
    return [results[n] for n in order]


def status(spec: SweepSpec, folder: Path) -> list[tuple[str, str]]:
    """(run name, state) for every run of the sweep (``best-dm`` runs as named before they resolve)."""
    out = []
    for r in spec.runs:
        try:
            r = resolve(spec, folder, r)
        except SweepError:
            pass
        out.append((r.name, run_state(folder / "runs" / r.name)))
    return out
