"""``gaitref train``, ``gaitref eval`` and ``gaitref plot-run``. torch and rl load only inside them."""

from __future__ import annotations

import json
import math
import os
import sys
from pathlib import Path
from typing import Annotated

import typer

from gaitref.errors import GaitrefError


def _parse_target(text: str) -> tuple[float, float, float]:
    try:
        parts = tuple(float(x) for x in text.split(","))
    except ValueError:
        parts = ()
    if len(parts) != 3 or not all(math.isfinite(x) for x in parts):
        raise GaitrefError(f"--target must be vx,vy,wz (three finite numbers, m/s, m/s, rad/s), got {text!r}")
    return parts  # type: ignore[return-value]


def _parse_hidden(text: str) -> tuple[int, ...]:
    try:
        dims = tuple(int(x) for x in text.split(","))
    except ValueError:
        dims = ()
    if not dims or any(d < 1 for d in dims):
        raise GaitrefError(f"--hidden must be comma-separated layer sizes >= 1, e.g. 256,128,64 (got {text!r})")
    return dims


def train(
    ref_path: Annotated[Path, typer.Argument(metavar="REF", help="Reference file (.npz) to imitate.")],
    target: Annotated[str, typer.Option(help="Target walk vx,vy,wz [m/s, m/s, rad/s], e.g. 0.6,0,0.")] = "0.4,0,0",
    weights: Annotated[
        str, typer.Option(help="Weighting: ada (AdaMimic), dm0.2, dm0.5, dm0.8, ni (no imitation), or dm:<w>.")
    ] = "ada",
    envs: Annotated[int, typer.Option(help="Parallel simulations.")] = 2048,
    steps: Annotated[int, typer.Option(help="Environment steps per PPO iteration.")] = 24,
    iterations: Annotated[int, typer.Option(help="PPO iterations.")] = 300,
    seed: Annotated[int, typer.Option(help="Random seed.")] = 1,
    hidden: Annotated[
        str, typer.Option(help="Hidden layer sizes of actor and critic, comma separated.")
    ] = "256,128,64",
    save_interval: Annotated[int, typer.Option(help="Write a checkpoint every this many iterations.")] = 50,
    bf16: Annotated[bool, typer.Option(help="bf16 autocast in the PPO update (faster on some CPUs).")] = False,
    entropy_coef: Annotated[
        float, typer.Option(help="PPO entropy coefficient (legged_gym: 0.01; 0.001 learns faster here, "
                                 "see docs/training.md).")
    ] = 0.01,
    out: Annotated[
        Path | None, typer.Option(help="Run folder to create. Default: runs/<ref>_<weights>_<target>.")
    ] = None,
    resume: Annotated[
        Path | None, typer.Option(help="Continue this run folder for --iterations more (its config is reused).")
    ] = None,
    robot: Annotated[str | None, typer.Option(help="Robot spec, if the reference's robot is not built in.")] = None,
) -> None:
    """Learn a walking policy with PPO (rsl-rl) in MuJoCo, weighting imitation of REF by AdaMimic."""
    from gaitref import reference
    from gaitref.atomic import check_creatable_folder
    from rl.config import EnvConfig, PPOConfig, TrainConfig
    from rl.train import load_run_config
    from rl.weights import parse_weighting

    if resume is not None:  # every option is validated before any work starts
        saved = load_run_config(resume)
        cfg = TrainConfig.from_dict({**saved["train"], "iterations": iterations})
        run = resume
    else:
        cfg = TrainConfig(
            env=EnvConfig(num_envs=envs, target=_parse_target(target), weighting=weights),
            ppo=PPOConfig(num_steps_per_env=steps, actor_hidden=_parse_hidden(hidden),
                          critic_hidden=_parse_hidden(hidden), mixed_precision=bf16, entropy_coef=entropy_coef),
            iterations=iterations, save_interval=save_interval, seed=seed,
        )
        tgt = "_".join(f"{x:g}" for x in cfg.env.target)
        run = out or Path("runs") / f"{ref_path.stem}_{parse_weighting(weights).name}_{tgt}"
        if run.exists() and (not run.is_dir() or any(run.iterdir())):
            raise GaitrefError(f"run folder {run} exists and is not empty: choose another --out or --resume it")
        check_creatable_folder(run, what="run folder")  # its parent must exist and be writable
    ref, r = reference.load_with_robot(ref_path, robot)
    if resume is not None and saved.get("reference_hash") != ref.meta["content_hash"]:
        raise GaitrefError(f"{resume} was trained on another reference (content hash differs)")
    _run_training(r, ref, cfg, run, resume is not None, ref_path)


def _run_training(r, ref, cfg, run: Path, resume: bool, ref_path: Path) -> None:
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    from rl.train import train

    progress = Progress(
        TextColumn("it {task.fields[it]:>5}"), BarColumn(), TextColumn("{task.completed}/{task.total}"),
        TextColumn("{task.fields[sps]:>6.0f} samples/s  Performance {task.fields[perf]:.3f}  "
                   "Imitation {task.fields[imit]:.3f}  mean w^P {task.fields[omega]:.2f}"),
        TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(), disable=not sys.stderr.isatty(),
    )
    task = progress.add_task("train", total=cfg.iterations, it=0, sps=0.0, perf=0.0, imit=0.0, omega=0.0)
    quiet = progress.disable

    def on_iteration(row: dict, done: int, total: int) -> None:
        progress.update(task, completed=done, it=int(row["iteration"]), sps=row["samples_per_s"],
                        perf=row["performance"], imit=row["imitation"], omega=row["omega_mean"])
        if quiet and (done == 1 or done % 10 == 0 or done == total):
            print(f"it {int(row['iteration'])} ({done}/{total}): {row['samples_per_s']:.0f} samples/s, "
                  f"Performance {row['performance']:.3f}, Imitation {row['imitation']:.3f}, "
                  f"mean w^P {row['omega_mean']:.2f}", flush=True)

    print(f"training {cfg.iterations} iterations of {cfg.env.num_envs} envs x {cfg.ppo.num_steps_per_env} steps "
          f"({cfg.env.weighting}, target {cfg.env.target}) into {run}", flush=True)
    with progress:  # Ctrl-C: rl.train.Interrupted, which main() reports with exit code 130
        train(r, ref, cfg, run, resume=resume, reference_path=ref_path, on_iteration=on_iteration,
              notify=lambda text: print(f"gaitref: {text}", file=sys.stderr, flush=True))
    print(f"wrote {run}/policy.pt, policy.onnx, policy.json, progress.csv, checkpoints/")


def evaluate(
    run: Annotated[Path, typer.Argument(metavar="RUN", help="Training run folder.")],
    seconds: Annotated[float, typer.Option(help="Seconds to run the policy.")] = 20.0,
    ref_path: Annotated[
        Path | None, typer.Option("--ref", help="Reference file the run was trained on. Default: from the run.")
    ] = None,
    video: Annotated[Path | None, typer.Option(help="Offscreen render (.mp4).")] = None,
    json_out: Annotated[Path | None, typer.Option("--json", help="Write the figures to this JSON file.")] = None,
) -> None:
    """Run a trained policy deterministically on its target: velocity, falls, gait statistics."""
    if video is not None:
        os.environ.setdefault("MUJOCO_GL", "egl")
    from gaitref import reference
    from gaitref.atomic import check_writable
    from gaitref_cli.reference_cmds import print_summary
    from rl.evaluate import MAX_EVAL_S
    from rl.evaluate import evaluate as run_eval
    from rl.train import load_run_config

    if not (math.isfinite(seconds) and 0 < seconds <= MAX_EVAL_S):
        raise GaitrefError(f"--seconds must be a finite number in (0, {MAX_EVAL_S:g}] (got {seconds})")
    cfg = load_run_config(run)
    saved = cfg.get("reference_path")
    saved = saved if isinstance(saved, str) else None
    path = ref_path or (Path(saved) if saved else None)
    if path is None or not path.is_file():
        raise GaitrefError(f"pass --ref: the reference this run was trained on ({saved or 'not recorded'}) "
                           "is not found")
    ref, r = reference.load_with_robot(path)
    if ref.meta["content_hash"] != cfg.get("reference_hash"):
        raise GaitrefError(f"{path} is not the reference {run} was trained on (content hash differs)")
    for o, suffixes in ((video, (".mp4",)), (json_out, None)):
        if o is not None:
            check_writable(o, suffixes)
    recorder = None
    cb = None
    if video is not None:
        import mujoco

        from gaitref.video import VideoRecorder

        recorder = None

        def cb(env, k):  # noqa: ANN001
            nonlocal recorder
            if recorder is None:
                recorder = VideoRecorder(env.model, video, env.dt)
            data = env.batch.get_data(0)  # the state only: compute kinematics for the renderer
            mujoco.mj_forward(env.model, data)
            recorder(env.model, data, k)

    rep = run_eval(r, ref, run, seconds, frame_callback=cb)
    t, a = rep.target, rep.achieved
    print(f"achieved vx {a[0]:+.3f} m/s (target {t[0]:+.3f}), vy {a[1]:+.3f} (target {t[1]:+.3f}), "
          f"wz {a[2]:+.3f} rad/s (target {t[2]:+.3f}); falls: {rep.falls} in {rep.seconds:.1f} s")
    print_summary(f"eval {run}", {
        "step frequency": f"{rep.step_frequency_hz:.2f} Hz", "foot clearance": f"{rep.foot_clearance_m * 1000:.0f} mm",
        "double support": f"{rep.double_support_fraction * 100:.0f} %",
        "mean r^P / R*": f"{rep.mean_performance:.3f}",
    })
    if json_out is not None:
        from gaitref.atomic import write_text_atomic

        write_text_atomic(json_out, json.dumps(rep.to_dict(), indent=2))
    if recorder is not None:
        recorder.close()
        print(f"wrote {video}")


def plot_run(
    runs: Annotated[list[Path], typer.Argument(metavar="RUN...", help="One or more training run folders.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Figure to write (.png).")],
) -> None:
    """Learning curves (Performance, Imitation, mean w^P, episode length); several runs overlaid."""
    from gaitref.atomic import FIGURE_SUFFIXES, check_writable
    from rl.curves import plot_runs

    check_writable(out, FIGURE_SUFFIXES)
    plot_runs(runs, out)
    print(f"wrote {out}")


def register(app: typer.Typer) -> None:
    app.command()(train)
    app.command("eval")(evaluate)
    app.command("plot-run")(plot_run)
