"""Evaluating a command-box policy: a command schedule (tracking per segment, falls, gait) and a map over the box.

:func:`evaluate_schedule` runs ``N`` robots deterministically through a schedule of commands held
for a few seconds each (forward, turn, sideways, stop, ...), all robots the same schedule from
random phases of the reference, and reports per segment the mean achieved velocity and its error
(after a settling time at each change), falls, and the gait statistics of the whole run.
:func:`evaluate_map` holds one command per group of robots over a grid of the box and reports the
tracking error and falls at each grid point. :class:`TrackingCriterion` holds the thresholds of
the parameterized-walking issue (one place).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch

from gaitref.criterion import Samples, summarize
from gaitref.deploy.player import SegmentReport
from gaitref.deploy.schedule import Segment
from rl.env.mimic import MimicEnv
from rl.evaluation.rollout import record_step


@dataclass(frozen=True)
class TrackingCriterion:
    """A command-box policy *tracks* a schedule when: no robot falls; the time-weighted mean |vx error| and
    |wz error| over the segments (after settling) are within these bounds; and it steps with the
    reference's rhythm (step frequency within +-30 % of the reference's, clearance >= 50 % of its swing)."""

    vx_error: float = 0.08  # [m/s]
    wz_error: float = 0.20  # [rad/s]
    step_frequency_rel_tol: float = 0.30
    clearance_ratio: float = 0.50
    settle_s: float = 1.0  # seconds after each command change that are not scored


@dataclass
class ScheduleReport:
    """Result of :func:`evaluate_schedule`."""

    envs: int
    seconds: float
    falls: int
    segments: list[SegmentReport]
    mean_abs_error: list[float]  # time-weighted over segments, (vx, vy, wz)
    step_frequency_hz: float
    reference_step_frequency_hz: float
    swing_clearance_m: float
    reference_swing_height_m: float
    tracks: bool
    failed_checks: list[str] = field(default_factory=list)
    trace_time_s: list[float] = field(default_factory=list)
    trace_command: list[list[float]] = field(default_factory=list)
    trace_achieved: list[list[float]] = field(default_factory=list)  # mean over robots up, per step

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["segments"] = [s.to_dict() for s in self.segments]
        return d


def default_schedule(box: tuple[tuple[float, float], ...], seconds: float = 6.0) -> list[Segment]:
    """Ten segments (60 s at 6 s each) that visit the box: stand, forward, forward + turn, turn on the spot both
    ways, sideways both ways, backward, a diagonal with a turn, stop."""
    (vx0, vx1), (vy0, vy1), (wz0, wz1) = box
    cmds = [(0, 0, 0), (0.8 * vx1, 0, 0), (0.8 * vx1, 0, 0.8 * wz1), (0, 0, 0.8 * wz0), (0, 0, 0.8 * wz1),
            (0, 0.8 * vy1, 0), (0, 0.8 * vy0, 0), (0.8 * vx0, 0, 0), (0.5 * vx1, 0.5 * vy1, 0.5 * wz0), (0, 0, 0)]
    return [Segment(seconds, tuple(float(c) for c in cmd)) for cmd in cmds]  # type: ignore[misc]


def evaluate_schedule(env: MimicEnv, policy: Callable[[Any], torch.Tensor], schedule: list[Segment], *,
                      seed: int = 0, criterion: TrackingCriterion | None = None,
                      frame_callback: Callable[[MimicEnv, int], None] | None = None) -> ScheduleReport:
    """Run every robot of ``env`` (a command-box environment, episodes longer than the schedule) through
    ``schedule`` deterministically and report tracking, falls and gait (see the module docstring)."""
    crit = criterion or TrackingCriterion()
    steps_per = [max(1, int(round(s.seconds / env.dt))) for s in schedule]
    total = sum(steps_per)
    starts = np.cumsum([0, *steps_per])
    env.reseed(seed)
    env.hold_commands(np.array(schedule[0].command))
    env.reset_envs(np.arange(env.num_envs))
    env.pop_finished()
    env.pop_step_means()
    alive = np.ones(env.num_envs, dtype=bool)
    rec = Samples.empty(total, env.num_envs)
    obs = env.get_observations()
    seg = 0
    with torch.inference_mode():
        for k in range(total):
            if k == starts[seg + 1]:
                seg += 1
                env.hold_commands(np.array(schedule[seg].command))
                obs = env.get_observations()  # the new command is in the observation at once
            obs, _, done, extras = env.step(policy(obs))
            alive &= ~(done.numpy() & ~extras["time_outs"].numpy())
            record_step(rec, k, env, alive)
            if frame_callback is not None:
                frame_callback(env, k)
    vel, valid = rec.velocity, rec.valid
    settle = int(round(crit.settle_s / env.dt))
    segs, weighted, weight = [], np.zeros(3), 0.0
    for i, s in enumerate(schedule):
        sl = slice(starts[i] + min(settle, steps_per[i] - 1), starts[i + 1])
        v, ok = vel[sl], valid[sl]
        ach = (v * ok[..., None]).sum(axis=(0, 1)) / max(1, int(ok.sum())) if ok.any() else np.full(3, np.nan)
        err = np.abs(ach - np.array(s.command))
        segs.append(SegmentReport(start_s=float(starts[i] * env.dt), seconds=s.seconds, command=list(s.command),
                                  achieved=ach.tolist(), abs_error=err.tolist()))
        n = sl.stop - sl.start
        weighted += err * n
        weight += n
    mean_err = (weighted / max(weight, 1.0)).tolist()
    gait = summarize(rec, dt=env.dt, target=np.zeros(3), step_period_s=env.step_period_s,
                     swing_height_m=env.swing_height_m, double_support=env.double_support)
    failed = []
    if gait.falls:
        failed.append(f"{gait.falls} of {env.num_envs} fell")
    if not np.all(np.isfinite(mean_err)):
        failed.append("tracking not measured in every segment (no robot left up)")
    else:
        if not mean_err[0] <= crit.vx_error:
            failed.append(f"mean |vx error| {mean_err[0]:.3f} m/s > {crit.vx_error}")
        if not mean_err[2] <= crit.wz_error:
            failed.append(f"mean |wz error| {mean_err[2]:.3f} rad/s > {crit.wz_error}")
    f_ref = gait.reference_step_frequency_hz
    if not abs(gait.step_frequency_hz - f_ref) <= crit.step_frequency_rel_tol * f_ref:
        failed.append(f"step frequency {gait.step_frequency_hz:.2f} Hz vs the reference's {f_ref:.2f} Hz")
    if not gait.swing_clearance_m >= crit.clearance_ratio * gait.reference_swing_height_m:
        failed.append(f"swing clearance {gait.swing_clearance_m * 1000:.0f} mm < "
                      f"{crit.clearance_ratio * gait.reference_swing_height_m * 1000:.0f} mm")
    cmd_trace = np.repeat(np.array([s.command for s in schedule]), steps_per, axis=0)
    mean_trace = np.array([(vel[k] * valid[k][:, None]).sum(0) / max(1, int(valid[k].sum())) for k in range(total)])
    return ScheduleReport(
        envs=env.num_envs, seconds=total * env.dt, falls=gait.falls, segments=segs, mean_abs_error=mean_err,
        step_frequency_hz=gait.step_frequency_hz, reference_step_frequency_hz=f_ref,
        swing_clearance_m=gait.swing_clearance_m, reference_swing_height_m=gait.reference_swing_height_m,
        tracks=not failed, failed_checks=failed, trace_time_s=(np.arange(total) * env.dt).tolist(),
        trace_command=cmd_trace.tolist(), trace_achieved=mean_trace.tolist())


def command_grid(box: tuple[tuple[float, float], ...], counts: tuple[int, int, int] = (5, 3, 5)) -> np.ndarray:
    """``(P, 3)`` commands on a grid of the box with ``counts`` values per axis (one value on a fixed axis)."""
    axes = [np.linspace(lo, hi, n) if hi > lo else np.array([lo]) for (lo, hi), n in zip(box, counts, strict=True)]
    return np.array(np.meshgrid(*axes, indexing="ij")).reshape(3, -1).T


@dataclass
class MapReport:
    """Tracking over a grid of commands: per point the command, achieved velocity, |error| and falls."""

    commands: list[list[float]]
    achieved: list[list[float]]
    abs_error: list[list[float]]
    falls: list[int]
    robots_per_point: int
    seconds: float

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


class HeldCommands:
    """A deterministic roll-out that holds command ``p`` in robots ``p * r ... p * r + r - 1``
    (``r = env.num_envs / P``) for ``seconds``, from the reference state (``env.reseed(seed)``), the policy's
    actions under ``torch.inference_mode`` (only while stepping, not while the caller's code runs between yields).
    Iterating runs it: after each control step ``k`` it yields ``k``; read ``env.last_quantities`` and the like
    there. :attr:`alive` (num_envs,): the robots that have not fallen so far
    (a time-out is not a fall)."""

    def __init__(self, env: MimicEnv, policy: Callable[[Any], torch.Tensor], commands: np.ndarray, *,
                 seconds: float, seed: int = 0) -> None:
        if env.num_envs % len(commands):
            raise ValueError(f"{env.num_envs} robots cannot be split into {len(commands)} equal groups")
        self.env, self.policy, self.commands, self.seconds, self.seed = env, policy, commands, seconds, seed
        self.robots_per_command = env.num_envs // len(commands)
        self.alive = np.ones(env.num_envs, dtype=bool)

    def __iter__(self) -> Iterator[int]:
        env = self.env
        env.reseed(self.seed)
        env.hold_commands(np.repeat(self.commands, self.robots_per_command, axis=0))
        env.reset_envs(np.arange(env.num_envs))
        self.alive[:] = True
        obs = env.get_observations()
        for k in range(int(round(self.seconds / env.dt))):
            with torch.inference_mode():  # not across the yield: the caller's code runs outside it
                obs, _, done, extras = env.step(self.policy(obs))
            self.alive &= ~(done.numpy() & ~extras["time_outs"].numpy())
            yield k


def evaluate_map(env: MimicEnv, policy: Callable[[Any], torch.Tensor], commands: np.ndarray, *, seconds: float = 6.0,
                 settle_s: float = 2.0, seed: int = 0, on_step: Callable[[int], None] | None = None) -> MapReport:
    """Hold command ``p`` in robots ``p * r ... p * r + r - 1`` (``r = env.num_envs / P``) for ``seconds`` and
    score each command after ``settle_s`` (:class:`HeldCommands`). ``on_step(k)`` hears each control step ``k``
    (a diagnostic that reads the environment on the same roll-out)."""
    p = len(commands)
    settle = int(round(settle_s / env.dt))
    run = HeldCommands(env, policy, commands, seconds=seconds, seed=seed)
    vel_sum, n_sum = np.zeros((env.num_envs, 3)), np.zeros(env.num_envs)
    for k in run:
        if on_step is not None:
            on_step(k)
        if k >= settle:
            s = env.last_quantities
            v = np.concatenate([s.v_base[:, :2], s.w_base[:, 2:3]], axis=1)
            vel_sum += v * run.alive[:, None]
            n_sum += run.alive
    r, alive = run.robots_per_command, run.alive
    g_vel, g_n = vel_sum.reshape(p, r, 3).sum(1), n_sum.reshape(p, r).sum(1)
    ach = g_vel / np.maximum(g_n, 1)[:, None]
    ach[g_n == 0] = np.nan
    falls = (~alive).reshape(p, r).sum(1)
    return MapReport(commands=commands.tolist(), achieved=ach.tolist(), abs_error=np.abs(ach - commands).tolist(),
                     falls=falls.astype(int).tolist(), robots_per_point=r, seconds=seconds)


@dataclass(frozen=True)
class MapGains:
    """Issue 26's command-box figures of a :class:`MapReport`: the vx and yaw gains (mean achieved / commanded
    over the map's commands inside the library's reachable box whose |vx*| [m/s] or |wz*| [rad/s] is at least
    ``min_command``; ``nan`` where none is), the commands within both :class:`TrackingCriterion` bounds without
    a fall (over the whole map), and the falls at commands inside the reachable box. ``wz_gain_left`` and
    ``wz_gain_right``: the yaw gain over the left turns (wz* > 0) and the right turns (wz* < 0) alone; a policy
    that is not mirror-symmetric turns better to one side (:mod:`rl.env.symmetry`)."""

    vx_gain: float
    wz_gain: float
    vx_points: int
    wz_points: int
    within_bounds: int
    points: int
    falls_in_reachable_box: int
    min_command: float
    wz_gain_left: float = float("nan")
    wz_gain_right: float = float("nan")

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def within_bounds_mask(rep: MapReport, criterion: TrackingCriterion = TrackingCriterion()) -> np.ndarray:
    """``(M,)`` bool: the map's commands tracked within both of ``criterion``'s bounds (|vx err|, |wz err|) with no
    robot fallen (a command whose robots all fell has no error and is not within them)."""
    err, falls = np.array(rep.abs_error, dtype=float), np.array(rep.falls)
    return (np.nan_to_num(err[:, 0], nan=np.inf) <= criterion.vx_error) & (
        np.nan_to_num(err[:, 2], nan=np.inf) <= criterion.wz_error) & (falls == 0)


def velocity_gains(commands: np.ndarray, achieved: np.ndarray, use: np.ndarray, *, min_command: float = 0.2
                   ) -> tuple[tuple[float, int], tuple[float, int]]:
    """``((vx gain, commands), (wz gain, commands))``: per axis the mean of achieved / commanded over the
    commands (``(P, 3)``: vx [m/s], vy [m/s], wz [rad/s]) marked in ``use`` (``(P,)`` bool) whose command on that
    axis is at least ``min_command`` in magnitude and whose achieved velocity is known (not ``nan``); ``nan`` and 0
    where none is."""

    def gain(col: int) -> tuple[float, int]:
        ok = use & (np.abs(commands[:, col]) >= min_command - 1e-9) & np.isfinite(achieved[:, col])
        return (float(np.mean(achieved[ok, col] / commands[ok, col])) if ok.any() else float("nan")), int(ok.sum())

    return gain(0), gain(2)


def map_gains(rep: MapReport, reachable_box: dict[str, tuple[float, float]] | None, *, min_command: float = 0.2,
              criterion: TrackingCriterion = TrackingCriterion()) -> MapGains:
    """:class:`MapGains` of ``rep`` given the library's reachable box (``GaitLibrary.reachable_box()``: axis name
    ``vx``/``vy``/``wz`` -> (lo, hi); ``None``: no command is inside it). A command whose robots all fell has no
    achieved velocity and is left out of the gains (it counts as a fall)."""
    cmd, falls = np.array(rep.commands, dtype=float), np.array(rep.falls)
    if reachable_box is None:
        inside = np.zeros(len(cmd), dtype=bool)
    else:
        eps = 1e-9
        inside = np.all([(cmd[:, i] >= reachable_box[a][0] - eps) & (cmd[:, i] <= reachable_box[a][1] + eps)
                         for i, a in enumerate(("vx", "vy", "wz"))], axis=0)
    ach = np.array(rep.achieved, dtype=float)
    (gx, nx), (gw, nw) = velocity_gains(cmd, ach, inside, min_command=min_command)
    (_, _), (left, _) = velocity_gains(cmd, ach, inside & (cmd[:, 2] > 0), min_command=min_command)
    (_, _), (right, _) = velocity_gains(cmd, ach, inside & (cmd[:, 2] < 0), min_command=min_command)
    return MapGains(vx_gain=gx, wz_gain=gw, vx_points=nx, wz_points=nw,
                    within_bounds=int(within_bounds_mask(rep, criterion).sum()), points=len(cmd),
                    falls_in_reachable_box=int(falls[inside].sum()), min_command=min_command,
                    wz_gain_left=left, wz_gain_right=right)


def plot_schedule(rep: ScheduleReport, out: Path) -> Path:
    """Commanded (dashed) vs achieved (mean over the robots up) vx, vy, wz over the schedule."""
    from gaitref.plotting import _pyplot, save_figure

    plt = _pyplot()
    t = np.array(rep.trace_time_s)
    cmd, ach = np.array(rep.trace_command), np.array(rep.trace_achieved)
    k = max(1, int(round(0.5 / (t[1] - t[0])))) if len(t) > 1 else 1
    smooth = np.array([np.convolve(ach[:, i], np.ones(k) / k, mode="same") for i in range(3)]).T
    fig, axes = plt.subplots(3, 1, figsize=(11, 7), sharex=True)
    for i, (name, unit) in enumerate((("vx", "m/s"), ("vy", "m/s"), ("wz", "rad/s"))):
        axes[i].plot(t, cmd[:, i], "k--", lw=1.0, label="commanded")
        axes[i].plot(t, smooth[:, i], color="C0", lw=1.3, label="achieved (0.5 s mean)")
        axes[i].set_ylabel(f"{name} [{unit}]")
        axes[i].grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel("time [s]")
    e = rep.mean_abs_error
    fig.suptitle(f"command schedule, {rep.envs} robots: {rep.falls} falls; mean |error| vx {e[0]:.3f} m/s, "
                 f"vy {e[1]:.3f} m/s, wz {e[2]:.3f} rad/s; {rep.step_frequency_hz:.2f} steps/s")
    fig.tight_layout()
    return save_figure(fig, out)


def plot_map(rep: MapReport, out: Path) -> Path:
    """|vx error| and |wz error| over (vx, wz), one column per vy; falls printed in the cells."""
    from gaitref.plotting import _pyplot, save_figure

    plt = _pyplot()
    c, err = np.array(rep.commands), np.array(rep.abs_error)
    vxs, vys, wzs = (np.unique(c[:, i]) for i in range(3))
    fig, axes = plt.subplots(2, len(vys), figsize=(4.2 * len(vys), 7), squeeze=False)
    for j, vy in enumerate(vys):
        for row, (i, name, vmax) in enumerate(((0, "|vx error| [m/s]", 0.3), (2, "|wz error| [rad/s]", 0.8))):
            img = np.full((len(wzs), len(vxs)), np.nan)
            falls = np.zeros_like(img)
            for p, cmd in enumerate(c):
                if cmd[1] == vy:
                    a, b = np.searchsorted(wzs, cmd[2]), np.searchsorted(vxs, cmd[0])
                    img[a, b], falls[a, b] = err[p, i], rep.falls[p]
            ax = axes[row, j]
            im = ax.imshow(img, origin="lower", aspect="auto", vmin=0, vmax=vmax, cmap="viridis")
            ax.set_xticks(range(len(vxs)), [f"{v:+.2f}" for v in vxs], fontsize=7)
            ax.set_yticks(range(len(wzs)), [f"{v:+.2f}" for v in wzs], fontsize=7)
            for (a, b), f in np.ndenumerate(falls):
                if f:
                    ax.text(b, a, f"{int(f)}F", ha="center", va="center", color="w", fontsize=7)
            ax.set_title(f"{name}, vy = {vy:+.2f} m/s", fontsize=9)
            ax.set_xlabel("vx command [m/s]")
            ax.set_ylabel("wz command [rad/s]")
            fig.colorbar(im, ax=ax, fraction=0.046)
    fig.suptitle(f"tracking over the command box ({rep.robots_per_point} robots per command, {rep.seconds:g} s; "
                 "nF: robots that fell)")
    fig.tight_layout()
    return save_figure(fig, out)
