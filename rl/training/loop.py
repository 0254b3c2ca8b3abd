"""PPO training of an AdaMimic walking policy with rsl-rl-lib's OnPolicyRunner.

The runner builds PPO + GAE and the actor-critic from :meth:`rl.config.TrainConfig.rsl_rl_dict`;
the loop below is the runner's own ``learn`` loop (act, step, process, returns, update) with
gaitref's book-keeping around it: a progress bar, a CSV and TensorBoard log per iteration,
checkpoints, a clean Ctrl-C, resume, NaN checks that name where the NaN appeared, and the
final policy exported as TorchScript and ONNX with metadata. What it writes where: :mod:`rl.runs.folder`.
"""

from __future__ import annotations

import contextlib
import copy
import csv
import json
import math
import os
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import torch

from gaitref.atomic import (
    check_creatable_folder,
    interrupts_held,
    new_folder,
    write_json_atomic,
    write_text_atomic,
)
from gaitref.authoring.library import GaitLibrary
from gaitref.authoring.reference import Reference
from gaitref.errors import Interrupted, TrainingError
from gaitref.robot import Robot
from rl.config import TrainConfig
from rl.env.anchor import AnchorFade
from rl.env.clock_start import critic_start_rate
from rl.env.curriculum import TargetCurriculum
from rl.env.mimic import MimicEnv
from rl.env.randomization import RandomizationConfig
from rl.evaluation.rollout import WalkCriterion, WalkReport, evaluate_walking
from rl.runs.export import export_policy, policy_metadata
from rl.runs.folder import (
    CURRICULUM_COLUMNS,
    MIRROR_COLUMNS,
    TEXT_COLUMNS,
    checkpoints,
    load_checkpoint,
    load_run_config,
    progress_columns,
    ramp_column,
    read_checkpoint,
    restore_latest,
    run_physics,
    save_checkpoint,
    software_versions,
    truncate_progress,
)
from rl.training.noise import cap_noise_std, noise_ceiling, noise_std
from rl.training.runner import make_runner


def _check_finite(obs: Any, rewards: torch.Tensor, env: MimicEnv, it: int, step: int) -> None:
    for group, layout in (("policy", env.layout.actor), ("critic", env.layout.critic)):
        x = obs[group]
        bad = ~torch.isfinite(x)
        if bad.any():
            e, col = (int(v) for v in torch.nonzero(bad)[0])
            name, start = layout[0][0], 0
            for block, size in layout:
                if col < start + size:
                    name = block
                    break
                start += size
            raise TrainingError(f"NaN/inf in observation group {group!r}, block {name!r} (column {col}), "
                                f"environment {e}, iteration {it}, step {step}: the simulation diverged or an "
                                "observation is computed wrongly")
    bad = ~torch.isfinite(rewards)
    if bad.any():
        raise TrainingError(f"NaN/inf reward in environment {int(torch.nonzero(bad)[0, 0])}, iteration {it}, "
                            f"step {step}: a reward term is computed wrongly")


#: Longest wall-clock budget of ``--minutes``: a week.
MAX_MINUTES = 7 * 24 * 60


def check_minutes(minutes: float | None) -> float | None:
    """``minutes`` if it is None or a finite budget in (0, MAX_MINUTES]; else a TrainingError."""
    if minutes is not None and not (math.isfinite(minutes) and 0 < minutes <= MAX_MINUTES):
        raise TrainingError(f"--minutes must be a number of minutes in (0, {MAX_MINUTES}] (got {minutes})")
    return minutes


def train(robot: Robot, ref: Reference | GaitLibrary, cfg: TrainConfig, run: Path, *, resume: bool = False,
          reference_path: Path | None = None,
          on_iteration: Callable[[dict[str, float], int, int], bool | None] | None = None,
          notify: Callable[[str], None] | None = None, minutes: float | None = None,
          until_walks: bool = False, threads: int = 0) -> Path:
    """Train for ``cfg.iterations`` iterations into ``run``; with ``resume``, continue the run there.

    Every ``cfg.eval_interval`` iterations (and at the end) the policy is evaluated
    deterministically by :func:`rl.evaluation.rollout.evaluate_walking`; the first evaluation that walks is
    confirmed at once by a second one from other phases, and the pair's time and samples are the
    run's time-to-walk (``walking.json``). Training stops after ``cfg.iterations``, after
    ``minutes`` of wall time (counted over all sessions of the run), at the first stable walk
    (:data:`STABLE_EVALUATIONS` walking evaluations in a row) with ``until_walks``, or when
    ``on_iteration(row, done, total)`` (called after every
    iteration) returns True; it then saves and exports. ``notify(text)`` receives messages for
    the user (which checkpoint a resume starts from, evaluations, which files it skipped).

    Interrupt and failure semantics (``docs/reliability.md``): a Ctrl-C (KeyboardInterrupt) saves
    the state after the last *completed* iteration and raises :class:`Interrupted`; a fresh run
    interrupted or failing before any checkpoint exists leaves no run folder behind.
    ``threads``: torch threads (0: one per CPU; MuJoCo's are ``cfg.env.threads``). Returns the run folder.
    """
    run = Path(run)
    say = notify or (lambda _text: None)
    if resume:
        if not run.is_dir():
            raise TrainingError(f"cannot resume {run}: no such run folder")
    elif run.exists() and (not run.is_dir() or any(run.iterdir())):
        what = "is a file" if not run.is_dir() else "exists and is not empty"
        raise TrainingError(f"run folder {run} {what}: choose another --out or --resume it")
    torch.manual_seed(cfg.seed)
    torch.set_num_threads(threads or max(1, os.cpu_count() or 1))
    check_minutes(minutes)
    physics = None
    if resume:

        physics = run_physics(load_run_config(run))
    env = MimicEnv(robot, ref, cfg.env, seed=cfg.seed, physics=physics)
    eval_env = MimicEnv(robot, ref, replace(cfg.env, num_envs=cfg.eval_envs, episode_s=cfg.eval_seconds + 1.0,
                                            random_initial_episode_length=False, clock_random_start=False,
                                            randomization=RandomizationConfig()),  # nominal physics
                        seed=cfg.seed + 1,
                        physics=env.physics)
    if env.imitated_step_period_s != env.step_period_s:
        g = env.ref.gait
        say(f"--retime: imitating a reference gaitref re-made with quicker steps for the target, not the one given "
            f"(rl.env.cadence): "
            f"step period {env.step_period_s:.2f} -> {g.step_period:.2f} s, {1 / env.step_period_s:.2f} -> "
            f"{1 / g.step_period:.2f} steps/s, vx {g.vx:+.2f} m/s")
    runner = make_runner(env, cfg)
    alg = runner.alg
    meta = policy_metadata(robot, ref, env, cfg)
    csv_path = run / "progress.csv"
    prior_wall_s, walked, stable, streak, progress = 0.0, None, None, 0, 0.0
    if resume:
        last, ckpt, skipped = restore_latest(run, alg)
        for why in skipped:
            say(f"skipped {why}")
        say(f"resuming from {ckpt.name} (iteration {last})")
        if env.box is not None and env.box.focus is not None:
            _restore_focus(env.box.focus, ckpt, say)
        kept = truncate_progress(csv_path, last, progress_columns(cfg))
        try:
            prior_wall_s = float((kept or {}).get("wall_s") or 0.0)
            progress = float((kept or {}).get("curriculum_progress") or 0.0)
            if cfg.env.action_offset == "adaptive":
                env.anchor_share = eval_env.anchor_share = float((kept or {}).get("anchor_share")
                                                                 or cfg.env.anchor_share)
            record = json.loads((run / "walking.json").read_text())
            earlier = record["time_to_walk"]
            # a walk past the checkpoint was lost
            walked = earlier if earlier and earlier["iteration"] <= last else None
            held = record.get("stable_walk")
            stable = held if held and held["iteration"] <= last else None
            latest = record.get("last_evaluation") or {}
            streak = int(latest.get("streak", 0)) if walked and latest.get("iteration", last + 1) <= last else 0
        except (OSError, ValueError, KeyError, TypeError):
            pass
        start_it = last + 1
    else:
        check_creatable_folder(run, what="run folder")  # the parent exists and is writable
        start_it = 0
    stop = _StopRule(minutes=minutes, until_walks=until_walks, prior_wall_s=prior_wall_s, walked=walked,
                     stable=stable, streak=streak)
    curriculum = None
    if cfg.env.target_curriculum:
        g = env.ref.gait
        curriculum = (TargetCurriculum(start=(g.vx, g.vy, g.wz), target=cfg.env.target,
                                       lead=cfg.env.target_curriculum_lead,
                                       max_falls=cfg.env.target_curriculum_max_falls), progress)
        say(f"target curriculum (rl.env.curriculum): commands from the reference's ({g.vx:+.2f}, {g.vy:+.2f}, "
            f"{g.wz:+.2f}) to the target, {progress:.0%} of the way now")
    # a fresh run that fails or is interrupted before its first checkpoint leaves no run folder behind
    with contextlib.nullcontext() if resume else new_folder(run, holds_work=lambda r: bool(checkpoints(r))):
        if not resume:
            (run / "checkpoints").mkdir(parents=True, exist_ok=True)
            ref_file = str(Path(reference_path).resolve()) if reference_path is not None else None
            write_text_atomic(run / "config.json", json.dumps(
                {"train": cfg.to_dict(), "physics": meta["training_physics"], "reference_path": ref_file,
                 "robot_spec": str(robot.spec.spec_path), "versions": software_versions(),
                 # (the adaptive anchor's share moves: progress.csv and policy.json hold it, not this file)
                 **{k: v for k, v in meta.items() if k not in ("training_physics", "anchor_share")}}, indent=2))
            if isinstance(ref, GaitLibrary):  # the policy's offsets need it: it travels with the run (and player)
                from gaitref.authoring import library

                library.save(ref, run / "library.npz")
        return _learn(env, eval_env, runner, cfg, run, start_it, meta, on_iteration, stop, say, curriculum)


def _restore_focus(focus: Any, ckpt: Path, say: Callable[[str], None]) -> None:
    """Continue ``--command-sampling focus``'s cell scores from checkpoint ``ckpt`` (or say why it starts anew)."""
    saved = read_checkpoint(ckpt).get("command_focus")
    try:
        if saved is None:
            raise ValueError("the checkpoint holds none")
        focus.load_state(saved)
    except ValueError as e:
        say(f"--command-sampling focus starts uniform again: {e}")
        return
    say(f"--command-sampling focus continues: mastery {focus.mastery:.2f} over {int(focus.segments.sum())} "
        f"segments")


#: A run walks *stably* once this many consecutive periodic evaluations walk (the first of them confirmed at
#: once by an evaluation from other start states): the policy must keep the criterion while training goes on
#: for two more evaluation intervals, so a transient point of the learning curve (a first crossing that the
#: next update loses, as several runs did) is not handed over as a walking policy.
STABLE_EVALUATIONS = 3


@dataclass
class _StopRule:
    """When training stops besides its iteration count (see :func:`train`)."""

    minutes: float | None
    until_walks: bool
    prior_wall_s: float  # wall time of the run's earlier sessions [s]
    walked: dict[str, Any] | None = None  # the confirmed first walk, once there is one
    stable: dict[str, Any] | None = None  # the first stable walk (STABLE_EVALUATIONS in a row)
    streak: int = 0  # consecutive walking evaluations up to now (the confirmed first walk counts as one)

    def out_of_time(self, wall_s: float) -> bool:
        return self.minutes is not None and wall_s >= self.minutes * 60.0


def _eval_row(rep: WalkReport) -> dict[str, float | str]:
    a = rep.achieved
    return {"eval_vx": a[0], "eval_vy": a[1], "eval_wz": a[2], "eval_falls": rep.falls,
            "eval_step_hz": rep.step_frequency_hz, "eval_clearance_m": rep.swing_clearance_m,
            "eval_double_support": rep.double_support_fraction, "eval_imitation_rms": rep.imitation_rms_rad,
            "walks": int(rep.walks), "eval_failed": rep.failed_checks[0] if rep.failed_checks else ""}


def _learn(env: MimicEnv, eval_env: MimicEnv, runner: Any, cfg: TrainConfig, run: Path, start_it: int,
           meta: dict[str, Any], on_iteration: Callable[[dict[str, float], int, int], bool | None] | None,
           stop: _StopRule, say: Callable[[str], None],
           curriculum: tuple[TargetCurriculum, float] | None = None) -> Path:
    """The PPO loop of rsl-rl-lib 5.5's ``OnPolicyRunner.learn`` (act, step, process, returns, update)
    with gaitref's book-keeping: CSV and TensorBoard rows, evaluations, checkpoints, Ctrl-C, NaN checks;
    with ``curriculum`` (the curriculum, its progress), the training command follows it (:mod:`rl.env.curriculum`)."""
    from torch.utils.tensorboard import SummaryWriter

    alg = runner.alg
    csv_path = run / "progress.csv"
    columns = progress_columns(cfg)
    samples_per_it = cfg.env.num_envs * cfg.ppo.num_steps_per_env
    total = start_it + cfg.iterations
    prior_samples = start_it * samples_per_it
    t_start = time.perf_counter() - stop.prior_wall_s
    actor = alg.get_policy()

    def choose_clock_start() -> float:
        """The steered clock's start for evaluations and the policy: the rate the critic values most."""
        alg.eval_mode()
        try:
            eval_env.clock_start_rate = critic_start_rate(eval_env, alg.critic)
        finally:
            alg.train_mode()
        return eval_env.clock_start_rate

    def evaluate(seed: int, confirmation: bool = False) -> WalkReport:
        alg.eval_mode()
        try:
            return evaluate_walking(eval_env, actor, cfg.eval_seconds, seed=seed, confirmation=confirmation)
        finally:
            alg.train_mode()

    last = {"performance": 0.0, "imitation": 0.0, "episode_length_s": 0.0, "fall_fraction": 0.0,
            "vx": 0.0, "vy": 0.0, "wz": 0.0}
    completed: tuple[int, dict[str, Any] | None] = (start_it - 1, None)  # last finished iteration, its state
    saved_it = start_it - 1  # newest iteration on disk
    cur, progress = curriculum if curriculum is not None else (None, 0.0)
    fade = AnchorFade(cfg.env.anchor_fade_samples) if cfg.env.action_offset == "adaptive" else None
    if cur is not None:
        env.hold_commands(cur.command(progress))
    if cfg.env.rewards.ramp:  # a resumed run goes on from its samples' scales
        env.rewards = cfg.env.rewards.at_samples(prior_samples)
    obs = env.get_observations()
    _check_finite(obs, torch.zeros(env.num_envs), env, start_it, -1)
    alg.train_mode()
    # opened just before the loop, and closed on every way out of it: TensorBoard's writer thread must not
    # outlive a run folder that an interrupted set-up removes (it then fails at exit, a traceback on stderr);
    # an interrupt during its construction (which starts the thread) is delivered once it is assigned
    fcsv = writer = None

    def close_outputs() -> None:
        if fcsv is not None:
            fcsv.close()
        if writer is not None:
            writer.close()

    try:
        new_csv = not csv_path.exists() or csv_path.stat().st_size == 0
        fcsv = csv_path.open("a", newline="")
        with interrupts_held():
            writer = SummaryWriter(str(run / "tb"), purge_step=start_it if start_it else None)
        w = csv.DictWriter(fcsv, fieldnames=columns)
        if new_csv:
            w.writeheader()
        for it in range(start_it, total):
            if it > start_it and (stop.out_of_time(time.perf_counter() - t_start) or
                                  (stop.until_walks and stop.stable is not None)):
                break
            t0 = time.perf_counter()
            with torch.inference_mode():
                for step in range(cfg.ppo.num_steps_per_env):
                    actions = alg.act(obs)
                    obs, rewards, dones, extras = env.step(actions)
                    _check_finite(obs, rewards, env, it, step)
                    alg.process_env_step(obs, rewards, dones, extras)
                collect = time.perf_counter() - t0
                t1 = time.perf_counter()
                alg.compute_returns(obs)
            in_force = {ramp_column(key): env.rewards.scale(key)  # the scales of this iteration's steps
                        for key in cfg.env.rewards.ramp}
            losses = alg.update()
            samples_done = prior_samples + (it - start_it + 1) * samples_per_it
            cap_noise_std(actor, noise_ceiling(samples_done, cfg.ppo.init_noise_std, cfg.ppo.final_noise_std,
                                               cfg.ppo.noise_decay_samples))
            if cfg.env.rewards.ramp:
                env.rewards = cfg.env.rewards.at_samples(samples_done)
            learn = time.perf_counter() - t1
            for name, val in losses.items():
                if not math.isfinite(float(val)):
                    raise TrainingError(f"PPO {name} loss became {val} at iteration {it}: the learning diverged "
                                        "(try a lower learning rate)")
            eps = env.pop_finished()
            steps = env.pop_step_means()
            if eps:
                last = {"performance": float(eps["performance"].mean()), "imitation": float(eps["imitation"].mean()),
                        "episode_length_s": float(eps["episode_length_s"].mean()),
                        "fall_fraction": float(eps["fell"].mean()), "vx": float(eps["vx"].mean()),
                        "vy": float(eps["vy"].mean()), "wz": float(eps["wz"].mean())}
            row = {
                "iteration": it, "samples": samples_done,
                "wall_s": time.perf_counter() - t_start, "samples_per_s": samples_per_it / (collect + learn),
                **last, "omega_mean": steps["omega"], "performance_step": steps["performance"],
                "imitation_step": steps["imitation"], "episodes": len(eps.get("performance", ())),
                "value_loss": float(losses.get("value", losses.get("value_function", float("nan")))),
                "surrogate_loss": float(losses.get("surrogate", float("nan"))),
                "entropy": float(losses.get("entropy", float("nan"))), "learning_rate": float(alg.learning_rate),
                "action_std": noise_std(actor),
                **({MIRROR_COLUMNS[0]: float(losses["symmetry"])} if "symmetry" in losses else {}),
                "collect_s": collect, "learn_s": learn, **in_force,
                **{f"term_{k.replace('/', '_')}": float(eps[f"term/{k}"].mean()) if eps else ""
                   for k in env.term_names},
            }
            if cur is not None:  # the command of this iteration, then the next one's
                row.update(zip(CURRICULUM_COLUMNS[1:], (float(c) for c in env.command), strict=True))
                advanced = cur.advance(progress, (steps["vx"], steps["vy"], steps["wz"]),
                                       fall_fraction=last["fall_fraction"])  # the latest iteration with episodes
                if advanced != progress:
                    env.hold_commands(cur.command(advanced))
                    obs = env.get_observations()
                progress = row["curriculum_progress"] = advanced
            if env.has_clock_action:
                row["clock_rate"] = steps["clock_rate"]
            if env.box is not None and env.box.focus is not None:  # rl.env.command_focus
                row["command_mastery"] = env.box.focus.mastery
            if fade is not None:  # Eq. 6 moves the anchor (rl.env.anchor); the evaluation uses the same one
                share = fade.advance(env.anchor_share, steps["encouraged"], steps["discouraged"], samples_per_it)
                env.anchor_share = eval_env.anchor_share = share
                row.update(imitation_encouraged=steps["encouraged"], imitation_discouraged=steps["discouraged"],
                           anchor_share=share)
            final = it == total - 1 or stop.out_of_time(row["wall_s"])
            if (it + 1) % cfg.eval_interval == 0 or final:
                if env.steered_clock:  # evaluations start where the critic expects the most
                    row["clock_start_rate"] = choose_clock_start()
                rep = evaluate(cfg.seed + it)
                if not rep.walks:
                    stop.streak = 0
                elif stop.walked is not None:
                    stop.streak += 1
                else:  # a first crossing: confirm at once, from start states the first evaluation did not test
                    confirm = evaluate(cfg.seed + it + 1_000_003, confirmation=True)
                    if confirm.walks:
                        stop.walked = {"iteration": it, "samples": row["samples"],
                                       "wall_s": time.perf_counter() - t_start, "report": rep.to_dict(),
                                       "confirmation": confirm.to_dict()}
                        stop.streak = 1
                        say(f"walks at iteration {it} ({stop.walked['wall_s']:.0f} s, {row['samples']} samples)")
                if stop.walked is not None and stop.stable is None and stop.streak >= STABLE_EVALUATIONS:
                    stop.stable = {"iteration": it, "samples": row["samples"],
                                   "wall_s": time.perf_counter() - t_start, "report": rep.to_dict()}
                    say(f"walks stably at iteration {it} ({stop.stable['wall_s']:.0f} s, {row['samples']} samples: "
                        f"{STABLE_EVALUATIONS} evaluations in a row)")
                # every evaluation: the first crossing and the stable walk so far (None: not yet), and this one
                write_json_atomic(run / "walking.json", {
                    "time_to_walk": stop.walked, "stable_walk": stop.stable,
                    "last_evaluation": {"iteration": it, "samples": row["samples"],
                                        "wall_s": time.perf_counter() - t_start, "walks": rep.walks,
                                        "failed_checks": rep.failed_checks, "achieved": rep.achieved,
                                        "streak": stop.streak},
                    "stable_evaluations": STABLE_EVALUATIONS, "criterion": asdict(WalkCriterion()),
                    "criterion_version": WalkCriterion.VERSION})
                row.update(_eval_row(rep))
                row["wall_s"] = time.perf_counter() - t_start
            state = copy.deepcopy(alg.save())
            if env.box is not None and env.box.focus is not None:  # a resume continues the focus's cell scores
                state["command_focus"] = env.box.focus.state()
            w.writerow(row)
            fcsv.flush()
            completed = (it, state)  # one assignment: an interrupt sees the old or the new pair, never a mix
            for k, v in row.items():
                if k not in ("iteration", "samples", "collect_s", "learn_s", *TEXT_COLUMNS) and v != "":
                    writer.add_scalar(f"gaitref/{k}" if not k.startswith("term_") else f"reward_terms/{k[5:]}",
                                      float(v), it)
            if it % cfg.save_interval == 0:
                save_checkpoint(state, it, run)
                saved_it = it
            if on_iteration is not None and on_iteration(row, it - start_it + 1, cfg.iterations):
                break
    except KeyboardInterrupt:
        close_outputs()
        done_it, state = completed
        if state is not None and done_it > saved_it:
            save_checkpoint(state, done_it, run)
            saved_it = done_it
        found = checkpoints(run)
        if not found:
            raise Interrupted("interrupted before the first iteration completed: nothing to keep, run folder "
                              "removed", None) from None
        truncate_progress(csv_path, saved_it, columns)
        ck = found[0][1]
        raise Interrupted(f"interrupted; iterations up to {found[0][0]} are saved in {ck}; continue with "
                          f"--resume {run}", ck) from None
    except BaseException:
        close_outputs()
        raise
    close_outputs()
    done_it, state = completed
    if state is not None and done_it > saved_it:
        save_checkpoint(state, done_it, run)
    if fade is not None:
        meta = {**meta, "anchor_share": float(env.anchor_share)}
    if cfg.select != "last":  # first: the steered clock's start below is the exported checkpoint's critic's
        meta = _load_selected(env, runner, run, meta, say, cfg.select, cfg.select_average)
    if env.steered_clock:  # the players start the clock where the evaluations did
        meta = {**meta, "clock": {**meta["clock"], "start_rate": choose_clock_start()}}
    export_policy(runner, run, meta)
    return run


def _load_selected(env: MimicEnv, runner: Any, run: Path, meta: dict[str, Any], say: Callable[[str], None],
                   mode: str, average: int = 1) -> dict[str, Any]:
    """Load into ``runner`` the candidate :func:`rl.evaluation.selection.select_checkpoint` chooses (with
    ``average`` >= 2, the averages of consecutive checkpoints are candidates too), write
    ``selection.json`` (every candidate's score, the seconds it took) and return ``meta`` saying which it is."""
    from rl.evaluation.selection import select_checkpoint

    t0 = time.perf_counter()
    what = ("the held-out schedule" if mode == "schedule" else
            "the held-out schedule and starts drawn across the box" + (" (their gains)" if mode == "gains" else ""))
    say(f"choosing the policy to export: the later checkpoints on {what} (--select {mode})")
    sel = select_checkpoint(env.robot, env.library, run, mode=mode, average=average,
                            on_candidate=lambda c: say(f"  {c.line()}"))
    load_checkpoint(sel.path, runner.alg, sel.iteration)
    write_json_atomic(run / "selection.json", {**sel.to_dict(), "seconds": time.perf_counter() - t0})
    say(f"exporting {sel.chosen.name} ({time.perf_counter() - t0:.0f} s to choose; selection.json)")
    return {**meta, "checkpoint": {"iteration": sel.iteration, "selected_by": mode, "file": sel.path.name,
                                   "averaged": list(sel.averaged)}}


