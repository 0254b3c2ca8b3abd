"""``gaitref train``, ``gaitref eval`` and ``gaitref plot-run``. torch and rl load only inside them.

Training options left out take the preset's value (``--preset default``, ``paper`` or ``robust``): the
presets in :mod:`rl.presets` are the one source of the defaults.
"""

from __future__ import annotations

import json
import math
import os
import sys
from pathlib import Path
from typing import Annotated, Any

import typer

from gaitref.defaults import PERIODIC_SECONDS, VERDICT_ROBOTS, VERDICT_SECONDS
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


def _parse_pair(text: str, must: str) -> tuple[float, float]:
    """Two comma-separated numbers; else a GaitrefError ``must`` (what they must be) with the text given."""
    try:
        lo, hi = (float(x) for x in text.split(","))
    except ValueError:
        raise GaitrefError(f"{must} (got {text!r})") from None
    return lo, hi


def _parse_noise_decay(text: str) -> tuple[int, int]:
    must = "--noise-decay must be START,END in samples, e.g. 2000000,4000000"
    start, end = _parse_pair(text, must)
    try:
        return int(start), int(end)
    except (ValueError, OverflowError):  # nan, inf
        raise GaitrefError(f"{must} (got {text!r})") from None


def _check_source(ref_path: Path, commands: object) -> None:
    """A gait library needs --commands, a reference none (rl.env.commands.check_source), before other checks."""
    from gaitref.authoring.library import is_library
    from rl.env.commands import check_source

    if ref_path.is_file():
        check_source(ref_path, is_library(ref_path), commands)


def _read_randomization(path: Path):  # noqa: ANN202
    from gaitref.validate import read_toml
    from rl.env.randomization import RandomizationConfig

    return RandomizationConfig.from_dict(read_toml(path, GaitrefError, "randomization file"))


def _read_rewards(path: Path):  # noqa: ANN202
    from gaitref.validate import read_toml

    return read_toml(path, GaitrefError, "rewards file")


def train(
    ref_path: Annotated[Path, typer.Argument(metavar="REF", help="Reference file (.npz) to imitate, or a gait "
                                                                   "library (gaitref make --grid) with --commands.")],
    target: Annotated[str, typer.Option(help="Target walk vx,vy,wz [m/s, m/s, rad/s], e.g. 0.6,0,0 (with "
                                             "--commands: the command of the periodic evaluation).")] = "0.4,0,0",
    commands: Annotated[
        str | None, typer.Option(help="With a gait library: train one policy for a box of commands, e.g. "
                                      "'vx=-0.3:0.5,vy=-0.15:0.15,wz=-0.8:0.8' (lo:hi per axis; axes left out are "
                                      "0); each robot draws a new command every few seconds, some of them zero.")
    ] = None,
    reach: Annotated[
        str | None, typer.Option(help="With --commands: the reference of a command beyond the library's reachable "
                                      "box: 'box' (the box's edge) or 'grid' (as far toward the command as the "
                                      "library's grid holds references, e.g. faster straight walks than faster "
                                      "turns: GaitLibrary.reference_commands). Default: box.")
    ] = None,
    command_sampling: Annotated[
        str | None, typer.Option(help="With --commands: how each robot's commands are drawn: 'uniform' in the box, "
                                      "or 'focus' (more often in the parts of the box whose commands the policy "
                                      "does not yet track: up to 1 + --command-focus times as often; "
                                      "rl/env/command_focus.py). Default: uniform.")
    ] = None,
    command_focus: Annotated[
        float | None, typer.Option(help="With --command-sampling focus: the extra weight of a part of the box the "
                                        "policy never tracks, in [0, 10]. Default: 1 (drawn twice as often as a "
                                        "part it always tracks).")
    ] = None,
    command_edges: Annotated[
        float | None, typer.Option(help="With --commands: per axis, the share of the drawn commands put on the box's "
                                        "bound nearest the drawn value, in [0, 1] (its faces, edges and corners, "
                                        "which a map of the box scores and uniform draws all but miss). Default: 0.")
    ] = None,
    select: Annotated[
        str | None, typer.Option(help="The policy the run exports: 'last' (its newest checkpoint) or, with "
                                      "--commands, 'schedule' (of its later half of checkpoints, the one that "
                                      "tracks the run's default 60 s command schedule best, a set of commands held "
                                      "out from bench_box's map) or 'box' (of those, the one with the fewest falls "
                                      "on that schedule and from 800 starts at random commands across the box, "
                                      "then the best tracking over both; about 30 s per checkpoint) or 'gains' (as "
                                      "'box', but after the falls the starts' vx and yaw gains nearest 0.9-1.1, "
                                      "then the tracking). "
                                      "selection.json: rl/evaluation/selection.py. Default: last.")
    ] = None,
    select_average: Annotated[
        int | None, typer.Option(help="With --select: also offer the selection, as candidates ranked with the "
                                      "checkpoints, the average of every K consecutive later checkpoints (their "
                                      "weights; rl/runs/average.py), written as checkpoints/average_A-B.pt; the "
                                      "exported policy may be one. K in [2, 50]; about 30 s more per average "
                                      "with box or gains. Default: 1 (checkpoints only).", metavar="K")
    ] = None,
    weights: Annotated[
        str, typer.Option(help="Weighting: ada (AdaMimic), dm0.2, dm0.5, dm0.8, ni (no imitation), or dm:<w>.")
    ] = "ada",
    preset: Annotated[
        str, typer.Option(help="Settings: 'default' (learns fastest here, docs/training.md), 'paper' (Table 3 "
                               "and legged_gym's PPO exactly) or 'robust' (the default plus domain randomisation, "
                               "docs/robustness.md). The options below override it.")
    ] = "default",
    envs: Annotated[int | None, typer.Option(help="Parallel simulations. Default: the preset's.")] = None,
    steps: Annotated[int | None, typer.Option(help="Environment steps per PPO iteration. Default: the preset's.")
                     ] = None,
    episode_seconds: Annotated[
        float | None, typer.Option(help="Longest training episode [s] (legged_gym's episode_length_s); shorter "
                                        "episodes start more often from the reference's state. Default: 20.")
    ] = None,
    iterations: Annotated[int, typer.Option(help="PPO iterations (at most; see --minutes, --until-walks).")] = 300,
    minutes: Annotated[
        float | None, typer.Option(help="Stop after this many minutes of wall time (all sessions of the run).")
    ] = None,
    until_walks: Annotated[
        bool, typer.Option(help="Stop once the policy walks stably: three evaluations in a row walk (the first "
                                "confirmed at once from other start states); that policy is exported.")
    ] = False,
    seed: Annotated[int | None, typer.Option(help="Random seed. Default: 1.")] = None,
    hidden: Annotated[
        str | None, typer.Option(help="Hidden layer sizes of actor and critic, comma separated. Default: the preset's.")
    ] = None,
    save_interval: Annotated[int | None, typer.Option(help="Write a checkpoint every this many iterations.")] = None,
    eval_interval: Annotated[
        int | None, typer.Option(help="Evaluate the walking criterion every this many iterations.")
    ] = None,
    eval_seconds: Annotated[
        float | None, typer.Option(help=f"Length of each periodic walking evaluation [s] ({VERDICT_ROBOTS} robots). "
                                        f"Default: the preset's ({PERIODIC_SECONDS:g} s).")
    ] = None,
    bf16: Annotated[bool | None, typer.Option(help="bf16 autocast in the PPO update. Default: the preset's (default "
                                                  "and robust: on where the CPU has bf16 instructions).")
                    ] = None,
    symmetry: Annotated[
        bool | None, typer.Option(help="Left/right mirror augmentation of the PPO batches (rl/env/symmetry.py). "
                                       "Default: the preset's (off).")
    ] = None,
    mirror_loss: Annotated[
        float | None, typer.Option(metavar="COEF", help="Coefficient of the mirror loss: the actor's mean action on "
                                   "a left/right mirrored observation is pulled toward the mirror of its mean action "
                                   "(rsl-rl's Symmetry; the batch is not doubled). Default: the preset's (0: off).")
    ] = None,
    entropy_coef: Annotated[
        float | None, typer.Option(help="PPO entropy coefficient. Default: the preset's (paper 0.01, default 0.001).")
    ] = None,
    desired_kl: Annotated[
        float | None, typer.Option(help="KL target of PPO's adaptive learning rate. Default: the preset's (paper 0.01, "
                                        "default 0.03).")
    ] = None,
    noise_final: Annotated[
        float | None, typer.Option(help="Cap the exploration noise at the preset's initial action std, and lower that "
                                        "ceiling to this std over --noise-decay samples (rl/training/noise.py), so "
                                        "that the deployed mean action, not the noisy one, learns the gait. "
                                        "Default: the preset's (off: the std is learned freely).")
    ] = None,
    noise_decay: Annotated[
        str | None, typer.Option(help="With --noise-final: START,END [samples] of the ceiling's geometric decay. "
                                      "Default: 2000000,4000000.")
    ] = None,
    epochs: Annotated[
        int | None, typer.Option(help="PPO epochs over each iteration's samples. Default: the preset's (paper 5).")
    ] = None,
    mini_batches: Annotated[
        int | None, typer.Option(help="PPO mini-batches per epoch. Default: the preset's (paper 4).")
    ] = None,
    retime: Annotated[
        bool | None, typer.Option("--retime/--no-retime",
                                  help="Imitate not the reference given but one gaitref re-makes from it with up to "
                                       "25 % quicker steps for a faster target (the same steps; rl/env/cadence.py): "
                                       "a more developed reference than the user gave. Default: off in every preset.")
    ] = None,
    anchor: Annotated[
        str | None, typer.Option(help="What a zero action means: 'reference' (the reference's joint positions at the "
                                      "phase: residual actions, the default preset) or 'nominal' (the robot's nominal "
                                      "posture, the paper) or 'adaptive' (the reference's, sliding to the nominal "
                                      "posture while Eq. 6 discourages imitation, w^P > 1, and back while it "
                                      "encourages it: rl/env/anchor.py). Default: the preset's.")
    ] = None,
    clock: Annotated[
        str | None, typer.Option(help="How the reference's phase advances: 'reference' (one frame per control step, "
                                      "the reference's rhythm: every preset), 'learned' (the policy sets the rate, "
                                      "0.75-1.3 times the reference's, with one more action; the anchor, the "
                                      "imitation terms and the phase it observes follow: gaitref/simulation/"
                                      "timing.py) or 'steered' (the rate is a state the policy observes and moves "
                                      "with that action; training episodes start at rates drawn from --clock-rates, "
                                      "evaluations and players where the critic expects the most: "
                                      "rl/env/clock_start.py). Default: the preset's.")
    ] = None,
    clock_rates: Annotated[
        str | None, typer.Option(help="With --clock learned or steered: the lowest and highest phase rate as "
                                      "LO,HI, multiples of the reference's (LO in [-3, 1], HI in [1, 3]; a "
                                      "negative LO lets the policy play the reference backwards in time). "
                                      "Default: 0.75,1.3.")
    ] = None,
    clock_gain: Annotated[
        float | None, typer.Option(help="The rate one unit of the clock's action adds, in (0, 10]: with --clock "
                                        "learned rate = 1 + GAIN * action (default 0.5), with --clock steered "
                                        "GAIN per second (default 2.5); clipped to --clock-rates. A wide range "
                                        "wants a larger gain.")
    ] = None,
    clock_starts: Annotated[
        str | None, typer.Option(help="With --clock steered: where training episodes start the clock: 'range' "
                                      "(anywhere in --clock-rates) or 'toward' (in its part whose played reference "
                                      "moves along the command: rates <= 0 for a reference walking against it, "
                                      "i.e. played backwards in time). Default: range.")
    ] = None,
    target_curriculum: Annotated[
        bool | None, typer.Option("--target-curriculum/--no-target-curriculum",
                                  help="Command the training robots a velocity moving from the reference's to the "
                                       "target as they track it (rl/env/curriculum.py; for a target far from the "
                                       "reference, e.g. the other way). Default: off in every preset.")
    ] = None,
    curriculum_lead: Annotated[
        float | None, typer.Option(help="With --target-curriculum: how far the command may run ahead of the "
                                        "achieved velocity [m/s, rad/s] and still advance (0.28: the steepest "
                                        "slope of Table 3's velocity kernel). Default 0: the walking criterion's "
                                        "tolerances.")
    ] = None,
    curriculum_max_falls: Annotated[
        float | None, typer.Option(help="With --target-curriculum: advance the command only after an iteration in "
                                        "which at most this share of the finished episodes ended in a fall, so "
                                        "that robots still learning to stand do not move it. Default 1: always.")
    ] = None,
    randomization: Annotated[
        Path | None, typer.Option(help="TOML file of domain randomisation ranges (examples/randomization.toml, "
                                       "docs/robustness.md); replaces the preset's.")
    ] = None,
    rewards: Annotated[
        Path | None, typer.Option(help="TOML file of reward scales, tables [imitation], [performance], "
                                       "[regularization], [other] of term = scale (rl/rewards/terms.py); each table "
                                       "given replaces the preset's group. A table [ramp] of \"group.term\" = "
                                       "[final, start, end] moves an r^R or r^O scale linearly to its final value "
                                       "between two sample counts, e.g. \"other.fell\" = [-50.0, 10000000, "
                                       "14000000].")
    ] = None,
    out: Annotated[
        Path | None, typer.Option(help="Run folder to create. Default: runs/<ref>_<weights>_<target>.")
    ] = None,
    resume: Annotated[
        Path | None, typer.Option(help="Continue this run folder for --iterations more (its config is reused).")
    ] = None,
    robot: Annotated[str | None, typer.Option(help="Robot spec, if the reference's robot is not built in.")] = None,
) -> None:
    """Learn a walking policy with PPO (rsl-rl) in MuJoCo, weighting imitation of REF by AdaMimic."""
    from gaitref.atomic import check_creatable_folder
    from rl.config import TrainConfig
    from rl.presets import TrainOptions, build_config
    from rl.rewards.weights import parse_weighting
    from rl.runs.folder import load_run_config
    from rl.training.loop import check_minutes

    if resume is not None:  # every option is validated before any work starts
        saved = load_run_config(resume)
        cfg = TrainConfig.from_dict({**saved["train"], "iterations": iterations})
        _check_source(ref_path, cfg.env.commands)
        run = resume
    else:
        dims = _parse_hidden(hidden) if hidden is not None else None
        _check_source(ref_path, commands)
        for name, given in (("--reach", reach), ("--command-sampling", command_sampling),
                            ("--command-focus", command_focus), ("--command-edges", command_edges)):
            if given is not None and commands is None:
                raise GaitrefError(f"{name} goes with --commands (a gait library's command box)")
        if command_focus is not None and command_sampling != "focus":
            raise GaitrefError("--command-focus goes with --command-sampling focus")
        box = None
        if commands is not None:
            from rl.env.commands import parse_box

            box = parse_box(commands)
        cfg = build_config(preset, TrainOptions(
            target=_parse_target(target), weighting=weights, commands=box, library_reach=reach,
            command_sampling=command_sampling, command_focus=command_focus, command_edges=command_edges,
            num_envs=envs, episode_s=episode_seconds,
            num_steps_per_env=steps, select=select, select_average=select_average,
            hidden=dims, iterations=iterations, seed=seed, save_interval=save_interval, eval_interval=eval_interval,
            eval_seconds=eval_seconds, bf16=bf16, symmetry=symmetry, mirror_loss=mirror_loss, entropy_coef=entropy_coef,
            desired_kl=desired_kl,
            final_noise_std=noise_final,
            noise_decay_samples=_parse_noise_decay(noise_decay) if noise_decay is not None else None,
            num_learning_epochs=epochs, num_mini_batches=mini_batches,
            cadence=None if retime is None else ("target" if retime else "reference"), action_offset=anchor,
            clock=clock,
            clock_rate_range=(_parse_pair(clock_rates, "--clock-rates must be LO,HI, two numbers")
                              if clock_rates is not None else None),
            clock_gain=clock_gain, clock_starts=clock_starts,
            target_curriculum=target_curriculum, target_curriculum_lead=curriculum_lead,
            target_curriculum_max_falls=curriculum_max_falls,
            randomization=_read_randomization(randomization) if randomization is not None else None,
            reward_groups=_read_rewards(rewards) if rewards is not None else None))
        tgt = "box" if box is not None else "_".join(f"{x:g}" for x in cfg.env.target)
        run = out or Path("runs") / f"{ref_path.stem}_{parse_weighting(weights).name}_{tgt}"
        if run.exists() and (not run.is_dir() or any(run.iterdir())):
            raise GaitrefError(f"run folder {run} exists and is not empty: choose another --out or --resume it")
        check_creatable_folder(run, what="run folder")
    check_minutes(minutes)
    from gaitref.authoring import library

    ref, r = library.load_with_robot(ref_path, robot)
    if isinstance(ref, library.GaitLibrary):
        from rl.env.commands import check_box, servo_speed_note

        for note in (check_box(cfg.env.commands, ref, cfg.env.library_reach),
                     servo_speed_note(cfg.env.commands, ref, r)):
            if note:
                print(f"gaitref: note: {note}", file=sys.stderr)
    if resume is not None and saved.get("reference_hash") != ref.meta["content_hash"]:
        raise GaitrefError(f"{resume} was trained on another reference (content hash differs)")
    _run_training(r, ref, cfg, run, resume is not None, ref_path, minutes, until_walks)


def _run_training(r, ref, cfg, run: Path, resume: bool, ref_path: Path, minutes: float | None,
                  until_walks: bool) -> None:
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    from rl.training.loop import train

    progress = Progress(
        TextColumn("it {task.fields[it]:>5}"), BarColumn(), TextColumn("{task.completed}/{task.total}"),
        TextColumn("{task.fields[sps]:>6.0f} samples/s  Performance {task.fields[perf]:.3f}  "
                   "Imitation {task.fields[imit]:.3f}  mean w^P {task.fields[omega]:.2f}  {task.fields[walk]}"),
        TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(), disable=not sys.stderr.isatty(),
    )
    task = progress.add_task("train", total=cfg.iterations, it=0, sps=0.0, perf=0.0, imit=0.0, omega=0.0, walk="")
    quiet = progress.disable

    def on_iteration(row: dict, done: int, total: int) -> None:
        walk = progress.tasks[task].fields["walk"]
        if row.get("walks", "") != "":
            walk = (f"eval vx {row['eval_vx']:+.2f} m/s, {row['eval_step_hz']:.1f} steps/s, "
                    f"{row['eval_clearance_m'] * 1000:.0f} mm, falls {row['eval_falls']}: "
                    f"{'WALKS' if row['walks'] else 'not yet'}")
        progress.update(task, completed=done, it=int(row["iteration"]), sps=row["samples_per_s"],
                        perf=row["performance"], imit=row["imitation"], omega=row["omega_mean"], walk=walk)
        if quiet and (done == 1 or done % 10 == 0 or done == total or row.get("walks", "") != ""):
            print(f"it {int(row['iteration'])} ({done}/{total}, {row['wall_s']:.0f} s): "
                  f"{row['samples_per_s']:.0f} samples/s, Performance {row['performance']:.3f}, "
                  f"Imitation {row['imitation']:.3f}, mean w^P {row['omega_mean']:.2f}"
                  + (f"; {walk}" if row.get("walks", "") != "" else ""), flush=True)

    stops = [f"{cfg.iterations} iterations"] + ([f"{minutes:g} minutes"] if minutes else []) + (
        ["a stable walk"] if until_walks else [])
    what = (f"commands in {cfg.env.commands}, evaluated at {cfg.env.target}" if cfg.env.commands is not None
            else f"target {cfg.env.target}")
    print(f"training ({cfg.preset} preset, {cfg.env.weighting}, {what}) with "
          f"{cfg.env.num_envs} envs x {cfg.ppo.num_steps_per_env} steps per iteration into {run}; stops after "
          f"{' or '.join(stops)}", flush=True)
    with progress:  # Ctrl-C: rl.training.loop.Interrupted, which main() reports with exit code 130
        train(r, ref, cfg, run, resume=resume, reference_path=ref_path, on_iteration=on_iteration,
              notify=lambda text: print(f"gaitref: {text}", file=sys.stderr, flush=True), minutes=minutes,
              until_walks=until_walks)
    walked = run / "walking.json"
    record = json.loads(walked.read_text()) if walked.exists() else {}
    if record.get("time_to_walk"):
        t, held, latest = record["time_to_walk"], record.get("stable_walk"), record.get("last_evaluation")
        print(f"first walked at iteration {t['iteration']} (confirmed): {t['wall_s']:.0f} s, {t['samples']} samples")
        print(f"walks stably from iteration {held['iteration']}: {held['wall_s']:.0f} s, {held['samples']} samples"
              if held else "not yet walking stably (three evaluations in a row)")
        if latest:
            print(f"the last evaluation (iteration {latest['iteration']}): "
                  + ("walks" if latest["walks"] else "does not walk: " + "; ".join(latest["failed_checks"])))
    else:
        print("did not walk yet by the criterion of gaitref/criterion.py" + _last_evaluation(run))
    print(f"wrote {run}/policy.pt, policy.onnx, policy.json, progress.csv, checkpoints/")


def print_walk_report(title: str, rep: Any) -> None:
    """The figures of a :class:`rl.evaluation.rollout.WalkReport`, verdict first."""
    from gaitref_cli.reference_cmds import print_summary

    t, a = rep.target, rep.achieved
    print(("WALKS" if rep.walks else "DOES NOT WALK") + (f": {'; '.join(rep.failed_checks)}" if rep.failed_checks
                                                          else " (criterion v2, gaitref/criterion.py)"))
    print_summary(title, {
        "velocity": f"vx {a[0]:+.3f} m/s (target {t[0]:+.3f}), vy {a[1]:+.3f} (target {t[1]:+.3f}), "
                    f"wz {a[2]:+.3f} rad/s (target {t[2]:+.3f})",
        "falls": f"{rep.falls} of {rep.envs} robots in {rep.seconds:.1f} s",
        "step frequency": f"{rep.step_frequency_hz:.2f} Hz (reference {rep.reference_step_frequency_hz:.2f} Hz)",
        "swing clearance": f"{rep.swing_clearance_m * 1000:.0f} mm (reference swing height "
                           f"{rep.reference_swing_height_m * 1000:.0f} mm)",
        "double support": f"{rep.double_support_fraction * 100:.0f} % of the time",
        "imitation RMS": f"{rep.imitation_rms_rad:.3f} rad over the imitated joints",
        "torque-speed envelope": f"{rep.envelope_fraction * 100:.1f} % of the time at it; peak joint speed "
                                 f"{rep.peak_joint_speed_ratio * 100:.0f} % of the no-load speed",
        "mean |torque|": f"{rep.mean_abs_torque_nm:.2f} N m",
        "mechanical power": f"{rep.mechanical_power_w:.1f} W (cost of transport {rep.cost_of_transport:.2f})",
        "left/right stance": f"asymmetry index {rep.stance_asymmetry:.3f} (0: symmetric)",
    })


def evaluate(
    run: Annotated[Path, typer.Argument(metavar="RUN", help="Training run folder.")],
    seconds: Annotated[float, typer.Option(help="Seconds to run the policy.")] = VERDICT_SECONDS,
    envs: Annotated[int, typer.Option(help="Robots evaluated at once, from random phases of the reference.")
                    ] = VERDICT_ROBOTS,
    ref_path: Annotated[
        Path | None, typer.Option("--ref", help="Reference file the run was trained on. Default: from the run.")
    ] = None,
    video: Annotated[Path | None, typer.Option(help="Offscreen render of the first robot (.mp4).")] = None,
    side_by_side: Annotated[
        bool, typer.Option(help="With --video: the reference played open loop (left) next to the policy (right).")
    ] = False,
    frame: Annotated[
        Path | None, typer.Option(help="With --video: also write the frame at mid-video as a picture (.png).")
    ] = None,
    json_out: Annotated[Path | None, typer.Option("--json", help="Write the figures to this JSON file.")] = None,
    schedule: Annotated[
        Path | None, typer.Option(help="Command-box runs: a TOML schedule of [[segment]] seconds and command "
                                       "(examples/schedule.toml). Default for a command-box run: 60 s visiting "
                                       "its box (forward, turns, sideways, backward, stop).")
    ] = None,
    plot: Annotated[Path | None, typer.Option(help="Command-box runs: figure of commanded vs achieved velocity "
                                                   "over the schedule (.png).")] = None,
    map_out: Annotated[Path | None, typer.Option("--map", help="Command-box runs: figure of the tracking error "
                                                                "over a 5 x 3 x 5 grid of the box (.png).")] = None,
    deploy: Annotated[
        bool, typer.Option(help="The deploy report card instead: the policy under the conditions a robot brings "
                                "(other physics, servos, friction, masses, latency, noise, pushes, a standing "
                                "start, servo load), one verdict each; exit 3 unless every row passes. "
                                "--json writes every row's figures.")
    ] = False,
    card: Annotated[Path | None, typer.Option(help="With --deploy: the report card as a picture (.png).")] = None,
    sim_to_sim: Annotated[
        bool, typer.Option(help="Judge the policy in gaitref play's physics (2.5 ms step, 50 solver iterations) "
                                "instead of the physics it trained in (one-target runs).")
    ] = False,
) -> None:
    """Run a trained policy deterministically on its target: does it walk? Velocity, falls, gait statistics.
    A command-box run is also run through a command schedule (tracking per segment); --deploy prints the
    deploy report card."""
    if video is not None:
        os.environ.setdefault("MUJOCO_GL", "egl")
    from gaitref.atomic import check_writable
    from rl.evaluation.policy import check_seconds
    from rl.evaluation.policy import evaluate as run_eval
    from rl.runs.folder import load_run_config

    check_seconds(seconds)
    if not 1 <= envs <= 1024:
        raise GaitrefError(f"--envs must be in [1, 1024] (got {envs})")
    cfg = load_run_config(run)
    saved = cfg.get("reference_path")
    saved = saved if isinstance(saved, str) else None
    path = ref_path or (Path(saved) if saved else None)
    if path is None or not path.is_file():
        raise GaitrefError(f"pass --ref: the reference this run was trained on ({saved or 'not recorded'}) "
                           "is not found")
    for o, suffixes in ((video, (".mp4",)), (json_out, None), (frame, (".png",)), (plot, (".png",)),
                        (map_out, (".png",))):
        if o is not None:
            check_writable(o, suffixes)
    if (side_by_side or frame is not None) and video is None:
        raise GaitrefError("--side-by-side and --frame go with --video")
    if card is not None:
        check_writable(card, (".png",))
        if not deploy:
            raise GaitrefError("--card goes with --deploy")
    if sim_to_sim and (deploy or cfg["train"]["env"].get("commands") is not None):
        raise GaitrefError("--sim-to-sim is for one-target runs without --deploy (the deploy report card has "
                           "its own sim-to-sim row)")
    if deploy:
        if any(o is not None for o in (video, schedule, plot, map_out)):
            raise GaitrefError("--deploy runs its own conditions: leave out --video, --schedule, --plot and --map")
        if cfg["train"]["env"].get("commands") is not None:
            raise GaitrefError(f"{run} learned a command box: the deploy report card is for one-target runs "
                               "(not built for command boxes yet)")
        _deploy_card(run, path, envs, seconds, json_out, card)
        return
    from gaitref.authoring import library
    from gaitref.deploy.policy_file import trained_robot_spec

    ref, r = library.load_with_robot(path, trained_robot_spec(cfg))
    if ref.meta["content_hash"] != cfg.get("reference_hash"):
        raise GaitrefError(f"{path} is not the reference {run} was trained on (content hash differs)")
    from rl.evaluation.policy import EnvRecorder

    recorder = EnvRecorder(video) if video is not None else None

    boxed = cfg["train"]["env"].get("commands") is not None
    if not boxed and (schedule is not None or plot is not None or map_out is not None):
        raise GaitrefError(f"--schedule, --plot and --map are for command-box runs; {run} learned one target "
                           "(gaitref play --schedule plays any schedule with it)")
    segments = None
    if schedule is not None:
        from gaitref.deploy.schedule import read_schedule

        segments = read_schedule(schedule)
    physics = None
    if sim_to_sim:
        from gaitref.deploy.player import SIM_TO_SIM_PHYSICS as physics
    rep = run_eval(r, ref, run, seconds, envs=envs, frame_callback=recorder, physics=physics)
    from gaitref.atomic import write_json_atomic

    result: dict[str, Any] = rep.to_dict()
    if json_out is not None and not boxed:  # the figures are on disk before anything is printed (eval | head)
        write_json_atomic(json_out, result)
    print_walk_report(f"eval {run}" + (" at its target" if boxed else "")
                      + (" in play's physics (2.5 ms, 50 solver iterations)" if sim_to_sim else ""), rep)
    if boxed:
        result = {"target": result, **_eval_box(r, ref, run, segments, envs, plot, map_out)}
        if json_out is not None:
            write_json_atomic(json_out, result)
    if recorder is not None:
        from gaitref.simulation.video import beside_open_loop_reference, write_png, write_video

        frames = recorder.finish()
        if side_by_side:
            frames = beside_open_loop_reference(r, ref, seconds, frames)
        write_video(video, frames, recorder.fps)
        print(f"wrote {video}" + (" (left: the reference open loop; right: the policy)" if side_by_side else ""))
        if frame is not None:
            write_png(frame, frames[len(frames) // 2])
            print(f"wrote {frame}")


def _deploy_card(run: Path, ref_path: Path, envs: int, seconds: float, json_out: Path | None,
                 card_png: Path | None) -> None:
    """Print the deploy report card of ``run`` (and write it); CheckFailed (exit 3) unless every row passes."""
    import time

    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from gaitref.errors import CheckFailed
    from rl.evaluation.report_card import CONDITIONS, plot_card, report_card

    t0 = time.perf_counter()
    bar = Progress(TextColumn("deploy report card"), BarColumn(), TextColumn("{task.completed}/{task.total}"),
                   TextColumn("{task.fields[row]}"), TimeElapsedColumn(), disable=not sys.stderr.isatty(),
                   transient=True)
    task = bar.add_task("card", total=len(CONDITIONS), row="")

    def advance(name: str) -> None:
        done = [n for n, _ in CONDITIONS].index(name)
        bar.update(task, completed=done, row=name)

    with bar:
        rep = report_card(run, robots=envs, seconds=seconds, ref_path=ref_path, progress=advance)
    if json_out is not None:  # the files are on disk before anything is printed (eval --deploy | head)
        from gaitref.atomic import write_json_atomic

        write_json_atomic(json_out, rep.to_dict())
    if card_png is not None:
        plot_card(rep, card_png)
    print(f"deploy report card of {run} ({rep.robots} robots x {rep.seconds:g} s each, criterion v2, "
          f"{time.perf_counter() - t0:.0f} s)")
    width = max(len(r.name) for r in rep.rows)
    for r in rep.rows:
        mark = {True: "PASS", False: "FAIL", None: "skip"}[r.passed]
        print(f"  {r.name:<{width}}  {mark}  {r.line}")
    for written in (json_out, card_png):
        if written is not None:
            print(f"wrote {written}")
    if not rep.passed:
        raise CheckFailed(f"NOT READY FOR HARDWARE: {len(rep.failed)} of {len(rep.rows)} rows fail",
                          [f"{r.name}: {r.line}" for r in rep.failed])
    print("READY FOR HARDWARE: every row passes")


def _last_evaluation(run: Path) -> str:
    """``"; the last evaluation (iteration N) walks"`` (or ``does not walk``) from progress.csv, or ``""``."""
    import math

    from rl.runs.curves import read_progress

    try:
        p = read_progress(run)
    except GaitrefError:
        return ""
    evals = [(int(it), w) for it, w in zip(p["iteration"], p.get("walks", []), strict=False) if not math.isnan(w)]
    if not evals:
        return ""
    it, w = evals[-1]
    return f"; the last evaluation (iteration {it}) {'walks' if w else 'does not walk: see gaitref eval'}"


def _eval_box(r: Any, lib: Any, run: Path, segments: list | None, envs: int, plot: Path | None,
              map_out: Path | None) -> dict[str, Any]:
    """Schedule (and map) evaluation of a command-box run: prints the table, writes the figures."""
    from rl.evaluation.box import plot_map, plot_schedule
    from rl.evaluation.policy import evaluate_box

    sched, grid = evaluate_box(r, lib, run, segments, envs=envs, map_counts=(5, 3, 5) if map_out else None)
    e = sched.mean_abs_error
    print(("TRACKS" if sched.tracks else "DOES NOT TRACK") + (f": {'; '.join(sched.failed_checks)}"
                                                              if sched.failed_checks else " the schedule"))
    print(f"schedule: {sched.seconds:.0f} s, {sched.envs} robots, {sched.falls} falls; mean |error| vx {e[0]:.3f} "
          f"m/s, vy {e[1]:.3f} m/s, wz {e[2]:.3f} rad/s; {sched.step_frequency_hz:.2f} steps/s (reference "
          f"{sched.reference_step_frequency_hz:.2f}), clearance {sched.swing_clearance_m * 1000:.0f} mm")
    for s in sched.segments:
        c, a = s.command, s.achieved
        print(f"  {s.start_s:5.1f} s  command ({c[0]:+.2f}, {c[1]:+.2f}, {c[2]:+.2f})  achieved "
              f"({a[0]:+.2f}, {a[1]:+.2f}, {a[2]:+.2f})")
    if plot is not None:
        print(f"wrote {plot_schedule(sched, plot)}")
    out = {"schedule": {k: v for k, v in sched.to_dict().items() if not k.startswith("trace_")}}
    if grid is not None:
        print(f"wrote {plot_map(grid, map_out)}")
        out["map"] = grid.to_dict()
    return out


def plot_run(
    runs: Annotated[list[Path], typer.Argument(metavar="RUN...", help="One or more training run folders.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Figure to write (.png).")],
) -> None:
    """Learning curves (Performance, Imitation, mean w^P, episode length, gait); several runs overlaid."""
    from gaitref.atomic import FIGURE_SUFFIXES, check_writable
    from rl.runs.curves import plot_runs

    check_writable(out, FIGURE_SUFFIXES)
    plot_runs(runs, out)
    print(f"wrote {out}")


def register(app: typer.Typer) -> None:
    app.command()(train)
    app.command("eval")(evaluate)
    app.command("plot-run")(plot_run)
