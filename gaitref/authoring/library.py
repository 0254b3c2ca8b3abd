"""A gait library: the steady cycle of a casual reference at every point of a (vx, vy, wz) grid, in one file.

Every point uses the robot's same gait shape (step period, double support, swing height, body
height, foot spacing) and the same phase convention: frame 0 of each cycle is the lift-off of the
left foot (a point whose reference steps right first is shifted by one step), so the contact
pattern is one ``(F, 2)`` array for the whole library. :meth:`GaitLibrary.at` gives the cycle for
any command inside the grid by multilinear interpolation of the neighbouring grid points at equal
phase; at a grid point it returns that point's cycle exactly, and since joint limits are a box,
an interpolated joint angle stays within the limits of its neighbours.

Poses are stored relative to the cycle's first frame: base and feet positions in the frame of the
base's heading at frame 0 (``x`` forward, ``z`` up, origin below the base), yaws relative to it;
velocities in the same frame. Format (``docs/reference_format.md``, "Gait library"):
``numpy.load(path, allow_pickle=False)`` reads it; :func:`load` validates it.
"""

from __future__ import annotations

import json
import math
import os
import re
import time
import zipfile
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, fields, replace
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from gaitref._version import __version__
from gaitref.atomic import atomic_output, check_writable
from gaitref.authoring.gait import GaitParams
from gaitref.authoring.reference import content_hash
from gaitref.errors import GaitParamError, GaitrefError, IKError
from gaitref.robot import Robot

LIBRARY_KIND = "gaitref-library"
LIBRARY_VERSION = 1
AXES = ("vx", "vy", "wz")
UNITS = {"vx": "m/s", "vy": "m/s", "wz": "rad/s"}
#: Most values of one axis, and most grid points a library may hold.
MAX_AXIS_VALUES = 41
#: Per-point cycle arrays: name -> trailing shape (``j``: joints), after the grid axes and the F frames.
CYCLE_FIELDS: dict[str, tuple[str | int, ...]] = {
    "base_pos": (3,),
    "base_yaw": (),
    "base_lin_vel": (3,),
    "base_ang_vel": (3,),
    "joint_pos": ("j",),
    "joint_vel": ("j",),
    "foot_pos": (2, 3),
    "foot_yaw": (2,),
    "ik_residual": (),
}


class LibraryError(GaitrefError):
    """A gait library cannot be built, read, or does not cover a command."""


#: How far a library's references reach for a command (:meth:`GaitLibrary.reference_commands`).
REACHES = ("box", "grid")
_REACH_BISECTIONS = 12


def check_reach(reach: str) -> None:
    """A :class:`LibraryError` unless ``reach`` is one of :data:`REACHES`."""
    if reach not in REACHES:
        raise LibraryError(f"unknown reach {reach!r}: use {' or '.join(REACHES)}")


@dataclass(frozen=True)
class GaitCycle:
    """One steady gait cycle of ``F`` frames (see the module docstring for the frames).

    Attributes:
        command: (vx [m/s], vy [m/s], wz [rad/s]).
        base_pos: ``(F, 3)`` [m]; base_yaw: ``(F,)`` [rad]; base_lin_vel, base_ang_vel: ``(F, 3)``
        [m/s, rad/s]; joint_pos ``(F, j)`` [rad], joint_vel ``(F, j)`` [rad/s]; foot_pos ``(F, 2, 3)`` [m];
        foot_yaw ``(F, 2)`` [rad]; ik_residual ``(F,)``; contact ``(F, 2)`` (shared by the library).
    """

    command: tuple[float, float, float]
    base_pos: np.ndarray
    base_yaw: np.ndarray
    base_lin_vel: np.ndarray
    base_ang_vel: np.ndarray
    joint_pos: np.ndarray
    joint_vel: np.ndarray
    foot_pos: np.ndarray
    foot_yaw: np.ndarray
    ik_residual: np.ndarray
    contact: np.ndarray


def parse_grid(text: str) -> dict[str, np.ndarray]:
    """``"vx=-0.4:0.6:0.1,vy=-0.2:0.2:0.1,wz=-1:1:0.25"`` -> the values of each axis (ascending).

    Each axis is ``start:stop:step`` (stop included) or one value; axes left out are ``[0]``.
    """
    out: dict[str, np.ndarray] = {}
    for part in filter(None, (p.strip() for p in text.split(","))):
        m = re.fullmatch(r"(vx|vy|wz)=([^=]+)", part)
        if not m:
            raise LibraryError(f"--grid: {part!r} is not axis=start:stop:step or axis=value (axes vx, vy, wz)")
        axis, spec = m.groups()
        if axis in out:
            raise LibraryError(f"--grid: axis {axis} given twice")
        try:
            nums = [float(x) for x in spec.split(":")]
        except ValueError:
            raise LibraryError(f"--grid: {part!r}: not numbers") from None
        if not all(math.isfinite(x) for x in nums) or len(nums) not in (1, 3):
            raise LibraryError(f"--grid: {part!r} must be start:stop:step or one finite value")
        if len(nums) == 1:
            out[axis] = np.array(nums)
            continue
        start, stop, step = nums
        if not step > 0 or stop < start:
            raise LibraryError(f"--grid: {part!r} needs start <= stop and a step > 0")
        n = int(math.floor((stop - start) / step + 1e-9)) + 1
        if n > MAX_AXIS_VALUES:
            raise LibraryError(f"--grid: {part!r} has {n} values; at most {MAX_AXIS_VALUES} per axis")
        values = np.round(start + step * np.arange(n), 10)
        if abs(values[-1] - stop) > 1e-6 * max(1.0, abs(stop)):
            raise LibraryError(f"--grid: {part!r}: the step does not land on stop ({values[-1]:g})")
        out[axis] = values
    if not out:
        raise LibraryError("--grid: give at least one axis, e.g. vx=-0.4:0.6:0.1")
    return {a: out.get(a, np.zeros(1)) for a in AXES}


def _cycle_of(robot: Robot, params: GaitParams) -> dict[str, np.ndarray]:
    """The steady cycle of the reference for ``params``, starting at the left foot's lift-off, in the
    frame of the cycle's first frame; raises IKError / GaitParamError when it cannot be realised."""
    from gaitref.authoring.ik import solve_path
    from gaitref.authoring.keyframes import RIGHT, first_swing_side, interpolate, plan_keyframes
    from gaitref.rotations import rot_z

    p = params.with_(cycles=3)
    fpc = p.frames_per_cycle
    if fpc % 2:
        raise GaitParamError(f"a library needs an even number of frames per cycle (got {fpc}: step period "
                             f"{p.step_period} s at {p.dt} s)")
    path = interpolate(p, plan_keyframes(p))
    start = fpc + (fpc // 2 if first_swing_side(p) == RIGHT else 0)
    window = slice(start, start + fpc)
    cut = replace(path, **{f.name: getattr(path, f.name)[window] for f in fields(path)})
    sol = solve_path(robot, cut)
    yaw0 = float(cut.base_yaw[0])
    R0 = rot_z(np.array(-yaw0))
    origin = np.array([cut.base_pos[0, 0], cut.base_pos[0, 1], 0.0])
    q = sol.q
    qd = (np.roll(q, -1, axis=0) - np.roll(q, 1, axis=0)) / (2.0 * p.dt)  # the cycle is periodic
    return {
        "base_pos": (cut.base_pos - origin) @ R0.T,
        "base_yaw": cut.base_yaw - yaw0,
        "base_lin_vel": cut.base_lin_vel @ R0.T,
        "base_ang_vel": cut.base_ang_vel @ R0.T,
        "joint_pos": q,
        "joint_vel": qd,
        "foot_pos": (cut.foot_pos - origin) @ R0.T,
        "foot_yaw": cut.foot_yaw - yaw0,
        "ik_residual": sol.residual,
        "contact": cut.contact,
    }


_WORKER: dict[str, Any] = {}


def _worker_init(robot_name: str) -> None:
    from gaitref.robot import load_robot

    _WORKER["robot"] = load_robot(robot_name)


def _build_points(args: tuple[dict[str, float], list[tuple[int, tuple[float, float, float]]]]) -> list[Any]:
    gait, points = args
    robot = _WORKER["robot"]
    out = []
    for i, (vx, vy, wz) in points:
        try:
            out.append((i, _cycle_of(robot, GaitParams.for_robot(gait, vx=vx, vy=vy, wz=wz)), None))
        except (IKError, GaitParamError) as e:
            out.append((i, None, " ".join(str(e).split())))
    return out


@dataclass(frozen=True)
class GaitLibrary:
    """A grid of steady gait cycles (see the module docstring).

    Attributes:
        axes: ascending values of vx [m/s], vy [m/s], wz [rad/s].
        reachable: ``(nvx, nvy, nwz)`` True where IK realised the point.
        cycles: name -> ``(nvx, nvy, nwz, F, ...)`` arrays of :data:`CYCLE_FIELDS` (zeros where unreachable).
        contact: ``(F, 2)`` stance pattern shared by every point (left, right).
        meta: robot, joint names, imitated joints, dt, the gait shape, build figures, unreachable points.
    """

    axes: dict[str, np.ndarray]
    reachable: np.ndarray
    cycles: dict[str, np.ndarray]
    contact: np.ndarray
    meta: dict[str, Any]

    @property
    def shape(self) -> tuple[int, int, int]:
        return tuple(len(self.axes[a]) for a in AXES)  # type: ignore[return-value]

    @property
    def frames(self) -> int:
        return self.contact.shape[0]

    @property
    def dt(self) -> float:
        return float(self.meta["dt"])

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(self.meta["joint_names"])

    def reachable_box(self) -> dict[str, tuple[float, float]] | None:
        """The largest axis-aligned box of grid points that are all reachable (by point count, ties to the
        box nearest the origin); ``None`` if no point is."""
        return self._box

    @cached_property
    def _box(self) -> dict[str, tuple[float, float]] | None:
        return _largest_box(self.reachable, self.axes)

    def reference_commands(self, commands: np.ndarray, reach: str = "box") -> np.ndarray:
        """The commands whose cycles to imitate for ``(M, 3)`` commands.

        ``reach`` (:data:`REACHES`) says how far the library reaches:

        - ``"box"``: each command is clipped into the reachable box (:meth:`reachable_box`), so a command
          beyond it imitates the nearest casual reference on the box's edge;
        - ``"grid"``: each command that :meth:`blend` can serve imitates its own cycle, and any other the
          farthest command that it can serve on the segment from the box-clipped command to it. A library
          whose grid reaches past the box along an axis (e.g. faster straight walks than faster turning
          ones) serves those commands with its own references instead of the box edge's.

        AdaMimic trades imitation for the commanded velocity where the command and its reference disagree.
        """
        check_reach(reach)
        box = self.reachable_box()
        if box is None:
            raise LibraryError("no grid point of the library is reachable")
        lo = np.array([box[a][0] for a in AXES])
        hi = np.array([box[a][1] for a in AXES])
        commands = np.atleast_2d(np.asarray(commands, dtype=float))
        inside = np.clip(commands, lo, hi)
        if reach == "box":
            return inside
        step = commands - inside
        t_ok, t_bad = np.zeros(len(commands)), np.ones(len(commands))
        done = self.blendable(commands)
        t_ok[done] = 1.0
        for _ in range(_REACH_BISECTIONS):  # the farthest servable point of each segment, to 1 / 2**12 of it
            t = 0.5 * (t_ok + t_bad)
            ok = self.blendable(inside + t[:, None] * step)
            t_ok = np.where(~done & ok, t, t_ok)
            t_bad = np.where(~done & ~ok, t, t_bad)
        return inside + t_ok[:, None] * step

    def blendable(self, commands: np.ndarray) -> np.ndarray:
        """``(M,)`` True where :meth:`blend` serves the ``(M, 3)`` commands: inside the grid, and every grid point
        that the command's blend weighs reachable."""
        commands = np.atleast_2d(np.asarray(commands, dtype=float))
        ok = ~np.any([out for _, out in self._outside_grid(commands)], axis=0)
        lo, hi = (np.array([self.axes[a][i] for a in AXES]) for i in (0, -1))
        safe = np.clip(np.where(ok[:, None], commands, lo), lo, hi)
        for idx, w in self._corners(safe):
            ok &= (w <= 1e-12) | self.reachable[idx]
        return ok

    def _outside_grid(self, commands: np.ndarray) -> list[tuple[str, np.ndarray]]:
        """Per axis, ``(M,)`` True where the ``(M, 3)`` commands leave the grid's range (or are not finite)."""
        out = []
        for k, a in enumerate(AXES):
            vals, v = self.axes[a], commands[:, k]
            tol = 1e-9 * np.maximum(1.0, np.abs(v))
            out.append((a, (v < vals[0] - tol) | (v > vals[-1] + tol) | ~np.isfinite(v)))
        return out

    def _corners(self, commands: np.ndarray) -> list[tuple[tuple[np.ndarray, ...], np.ndarray]]:
        """The 8 corners of each command's grid cell, as (grid index per axis, multilinear weight) of ``(M,)``
        arrays (commands inside the grid)."""
        lo_idx, frac = [], []
        for k, a in enumerate(AXES):
            vals, v = self.axes[a], commands[:, k]
            if len(vals) == 1:
                lo_idx.append(np.zeros(len(v), dtype=int))
                frac.append(np.zeros(len(v)))
                continue
            i = np.clip(np.searchsorted(vals, v, side="right") - 1, 0, len(vals) - 2)
            lo_idx.append(i)
            frac.append(np.clip((v - vals[i]) / (vals[i + 1] - vals[i]), 0.0, 1.0))
        corners = []
        for bits in np.ndindex(2, 2, 2):
            idx, w = [], np.ones(len(commands))
            for k, b in enumerate(bits):
                if len(self.axes[AXES[k]]) == 1 and b:
                    w = np.zeros(len(commands))
                    idx.append(lo_idx[k])
                    continue
                idx.append(lo_idx[k] + b)
                w = w * (frac[k] if b else 1.0 - frac[k])
            corners.append((tuple(idx), w))
        return corners

    def at(self, vx: float, vy: float = 0.0, wz: float = 0.0) -> GaitCycle:
        """The cycle for a command inside the grid: the neighbouring grid cycles blended at equal phase.

        Raises LibraryError if the command is outside the grid or a neighbour is unreachable.
        """
        command = (float(vx), float(vy), float(wz))
        blended = self.blend(np.array([command]))
        return GaitCycle(command=command, contact=self.contact.copy(), **{k: v[0] for k, v in blended.items()})

    def blend(self, commands: np.ndarray, names: tuple[str, ...] | None = None) -> dict[str, np.ndarray]:
        """:meth:`at` for ``(M, 3)`` commands at once: name -> ``(M, F, ...)`` arrays of :data:`CYCLE_FIELDS`
        (or of ``names``)."""
        commands = np.atleast_2d(np.asarray(commands, dtype=float))
        for k, (a, out) in enumerate(self._outside_grid(commands)):
            if out.any():
                vals, bad = self.axes[a], float(commands[np.argmax(out), k])
                raise LibraryError(f"{a} = {bad:+g} {UNITS[a]} is outside the library's {a} range "
                                   f"[{vals[0]:+g}, {vals[-1]:+g}]")
        corners = self._corners(commands)
        for idx, w in corners:
            missing = (w > 1e-12) & ~self.reachable[idx]
            if missing.any():
                m = int(np.argmax(missing))
                where = ", ".join(f"{a} {self.axes[a][i[m]]:+g}" for a, i in zip(AXES, idx, strict=True))
                cmd = ", ".join(f"{c:+g}" for c in commands[m])
                raise LibraryError(f"command ({cmd}) needs grid point ({where}), which IK could not reach; "
                                   f"reachable box: {format_box(self.reachable_box())}")
        out = {}
        for name in names or tuple(self.cycles):
            arr = self.cycles[name]
            acc = None
            for idx, w in corners:
                term = arr[idx] * w.reshape((-1,) + (1,) * (arr.ndim - 3))
                acc = term if acc is None else acc + term
            out[name] = acc
        return out

    def weights(self, command: tuple[float, float, float]) -> list[tuple[tuple[int, int, int], float]]:
        """The grid points and multilinear weights of ``command`` (weights > 0, summing to 1)."""
        per_axis = []
        for a, v in zip(AXES, command, strict=True):
            vals = self.axes[a]
            if len(vals) == 1:
                per_axis.append([(0, 1.0)])
                continue
            i = int(np.clip(np.searchsorted(vals, v, side="right") - 1, 0, len(vals) - 2))
            t = float(np.clip((v - vals[i]) / (vals[i + 1] - vals[i]), 0.0, 1.0))
            per_axis.append([(k, w) for k, w in ((i, 1.0 - t), (i + 1, t)) if w > 1e-12])
        return [((ix, iy, iz), wx * wy * wz) for ix, wx in per_axis[0] for iy, wy in per_axis[1]
                for iz, wz in per_axis[2]]

    def summary(self) -> dict[str, str]:
        """The figures ``gaitref make --grid`` and ``gaitref info`` print."""
        g = self.meta["gait"]
        n = int(self.reachable.size)
        axes = "; ".join(f"{a} {len(v)} values in [{v[0]:+g}, {v[-1]:+g}] {UNITS[a]}" for a, v in self.axes.items())
        return {
            "robot": self.meta["robot"]["name"],
            "grid": axes,
            "points": f"{n}, {int(self.reachable.sum())} reachable",
            "reachable box": format_box(self.reachable_box()),
            "cycle": f"{self.frames} frames at {1 / self.dt:.0f} Hz ({2 * g['step_period']:.2f} s); frame 0: left "
                     "foot lifts off",
            "gait shape": f"step period {g['step_period']:g} s, double support {g['double_support']:g}, swing "
                          f"{g['swing_height']:g} m, body {g['body_height']:g} m, feet {g['foot_spacing']:g} m apart",
            **({"peak speed": _speed_line(self.meta["servo_speed"], int(self.reachable.sum()))}
               if "servo_speed" in self.meta else {}),
            "build": f"{self.meta['build']['seconds']:.2f} s on {self.meta['build']['workers']} processes",
            "format": f"{LIBRARY_KIND} v{self.meta['format_version']}, gaitref {self.meta['gaitref_version']}",
        }


def _speed_line(speed: dict[str, Any], reachable: int) -> str:
    c = speed["command"]
    return (f"{speed['ratio_max'] * 100:.0f} % of the servo limit ({speed['joint']} at ({c[0]:+g}, {c[1]:+g}, "
            f"{c[2]:+g})); {speed['cycles_over_limit']} of {reachable} reachable cycles ask more than 100 %")


def in_heading_frame(base_yaw: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Vectors ``v`` (..., 3) stored in a cycle's frame-0 heading frame, expressed in each frame's own heading
    frame (yaw ``base_yaw`` (...) relative to frame 0), as a reference state initialisation needs them."""
    from gaitref.rotations import rot_z

    return np.einsum("...ij,...j->...i", rot_z(-np.asarray(base_yaw)), v)


def format_box(box: dict[str, tuple[float, float]] | None) -> str:
    if box is None:
        return "no grid point is reachable"
    return ", ".join(f"{a} in [{lo:+g}, {hi:+g}] {UNITS[a]}" for a, (lo, hi) in box.items())


def _largest_box(ok: np.ndarray, axes: dict[str, np.ndarray]) -> dict[str, tuple[float, float]] | None:
    if not ok.any():
        return None
    c = np.zeros(tuple(s + 1 for s in ok.shape), dtype=np.int64)
    c[1:, 1:, 1:] = ok.astype(np.int64).cumsum(0).cumsum(1).cumsum(2)
    centre = [int(np.argmin(np.abs(axes[a]))) for a in AXES]
    best, best_key = None, None
    nx, ny, nz = ok.shape
    for x0 in range(nx):
        for x1 in range(x0 + 1, nx + 1):
            for y0 in range(ny):
                for y1 in range(y0 + 1, ny + 1):
                    for z0 in range(nz):
                        for z1 in range(z0 + 1, nz + 1):
                            count = (c[x1, y1, z1] - c[x0, y1, z1] - c[x1, y0, z1] - c[x1, y1, z0] + c[x0, y0, z1]
                                     + c[x0, y1, z0] + c[x1, y0, z0] - c[x0, y0, z0])
                            vol = (x1 - x0) * (y1 - y0) * (z1 - z0)
                            if count != vol:
                                break  # a larger z1 only adds points to an already broken box
                            dist = sum(max(lo - m, 0, m - hi + 1) for lo, hi, m in
                                       ((x0, x1, centre[0]), (y0, y1, centre[1]), (z0, z1, centre[2])))
                            key = (vol, -dist)
                            if best_key is None or key > best_key:
                                best_key, best = key, (x0, x1, y0, y1, z0, z1)
    x0, x1, y0, y1, z0, z1 = best
    return {a: (float(axes[a][lo]), float(axes[a][hi - 1])) for a, lo, hi in
            (("vx", x0, x1), ("vy", y0, y1), ("wz", z0, z1))}


def build_library(robot: Robot, axes: dict[str, np.ndarray], *, gait: dict[str, float] | None = None,
                  workers: int | None = None) -> GaitLibrary:
    """Make the cycle of every grid point in parallel (``workers`` processes, default one per CPU).

    ``gait`` overrides the robot's ``[gait]`` shape (step_period, double_support, swing_height,
    body_height, foot_spacing). Points IK cannot realise are kept as unreachable and listed in
    ``meta["unreachable"]``; an error if none is reachable.
    """
    t0 = time.perf_counter()
    shape = tuple(len(axes[a]) for a in AXES)
    shape_gait = {**robot.spec.gait_defaults, **(gait or {})}
    GaitParams.for_robot(shape_gait)  # the shape itself must be valid
    grid = [(i, (float(axes["vx"][ix]), float(axes["vy"][iy]), float(axes["wz"][iz])))
            for i, (ix, iy, iz) in enumerate(np.ndindex(*shape))]
    workers = max(1, min(workers or os.cpu_count() or 1, len(grid)))
    chunks = [(shape_gait, grid[k::workers]) for k in range(workers)]
    _WORKER["robot"] = robot  # forked workers inherit it; spawned ones load it
    if workers == 1:
        results = [r for c in chunks for r in _build_points(c)]
    else:
        import multiprocessing

        fork = "fork" in multiprocessing.get_all_start_methods()
        ctx = multiprocessing.get_context("fork" if fork else "spawn")
        init = {} if fork else {"initializer": _worker_init, "initargs": (str(robot.spec.spec_path),)}
        with ProcessPoolExecutor(workers, mp_context=ctx, **init) as pool:
            results = [r for part in pool.map(_build_points, chunks) for r in part]
    results.sort(key=lambda r: r[0])
    first = next((c for _, c, _ in results if c is not None), None)
    if first is None:
        cmd = ", ".join(f"{a} {v:+g}" for a, v in zip(AXES, grid[0][1], strict=True))
        raise LibraryError(f"no point of the grid is reachable; at ({cmd}): {results[0][2]}")
    F = first["joint_pos"].shape[0]
    reachable = np.zeros(shape, dtype=bool)
    cycles = {name: np.zeros(shape + (F,) + tuple(robot.nj if s == "j" else s for s in tail))
              for name, tail in CYCLE_FIELDS.items()}
    unreachable = []
    for (i, cmd), (_, cyc, why) in zip(grid, results, strict=True):
        idx = np.unravel_index(i, shape)
        if cyc is None:
            unreachable.append({"command": list(cmd), "why": why})
            continue
        if not np.array_equal(cyc["contact"], first["contact"]):
            raise LibraryError(f"grid point {cmd} has another contact pattern than the first point (a bug)")
        reachable[idx] = True
        for name in CYCLE_FIELDS:
            cycles[name][idx] = cyc[name]
    params = GaitParams.for_robot(shape_gait)
    meta = {
        "kind": LIBRARY_KIND, "format_version": LIBRARY_VERSION, "gaitref_version": __version__,
        "robot": {"name": robot.name, "model_hash": robot.model_hash},
        "joint_names": list(robot.joint_names), "imitated_joints": list(robot.spec.imitated),
        "dt": params.dt,
        "gait": {k: getattr(params, k) for k in ("step_period", "double_support", "swing_height", "body_height",
                                                  "foot_spacing")},
        "frames_per_cycle": F,
        "unreachable": unreachable,
        "servo_speed": _servo_speed(robot, cycles["joint_vel"], reachable, grid),
        "build": {"seconds": time.perf_counter() - t0, "workers": workers},
    }
    return GaitLibrary(axes={a: np.asarray(axes[a], dtype=float) for a in AXES}, reachable=reachable, cycles=cycles,
                       contact=first["contact"].copy(), meta=meta)


def peak_speed_ratio(robot: Robot, joint_vel: np.ndarray) -> np.ndarray:
    """``(..., nj)`` each joint's peak |speed| over a cycle's frames (``joint_vel`` ``(..., F, nj)`` [rad/s], the
    robot's joint order) over its speed limit, for a servo its no-load speed, where it has no torque left (0 for a
    joint without a finite limit)."""
    limit = np.where(np.isfinite(robot.v_max) & (robot.v_max > 0), robot.v_max, np.inf)
    return np.abs(joint_vel).max(axis=-2) / limit


@dataclass(frozen=True)
class BoxSpeedDemand:
    """What a library's reachable grid cycles inside a box of commands ask of the joints' speed limits
    (:func:`peak_speed_ratio`, each cycle's highest joint).

    Attributes:
        cycles: reachable grid cycles inside the box.
        over_limit: those asking some joint for more than its limit (a servo's no-load speed).
        median_ratio, max_ratio: the median and highest cycle peak [-] (``nan`` when no cycle is inside).
    """

    cycles: int
    over_limit: int
    median_ratio: float
    max_ratio: float


def box_speed_demand(lib: GaitLibrary, robot: Robot,
                     box: tuple[tuple[float, float], tuple[float, float], tuple[float, float]]) -> BoxSpeedDemand:
    """:class:`BoxSpeedDemand` of ``lib``'s reachable grid cycles whose command lies inside ``box`` ((lo, hi) per
    vx [m/s], vy [m/s], wz [rad/s]), for ``robot`` (the library's joint order)."""
    inside = lib.reachable.copy()
    for i, ((lo, hi), a) in enumerate(zip(box, AXES, strict=True)):
        values = lib.axes[a]
        shape = [1, 1, 1]
        shape[i] = len(values)
        inside &= ((values >= lo - 1e-9) & (values <= hi + 1e-9)).reshape(shape)
    peak = peak_speed_ratio(robot, lib.cycles["joint_vel"][inside]).max(axis=-1)
    if not len(peak):
        return BoxSpeedDemand(0, 0, math.nan, math.nan)
    return BoxSpeedDemand(cycles=int(inside.sum()), over_limit=int((peak > 1.0).sum()),
                          median_ratio=float(np.median(peak)), max_ratio=float(peak.max()))


def _servo_speed(robot: Robot, joint_vel: np.ndarray, reachable: np.ndarray,
                 grid: list[tuple[int, tuple[float, float, float]]]) -> dict[str, Any]:
    """How fast the reachable cycles ask the joints to turn against their speed limits (:func:`peak_speed_ratio`):
    the highest ratio, its joint and command, and the cycles asking more than 1."""
    ratio = peak_speed_ratio(robot, joint_vel)  # (nvx, nvy, nwz, nj)
    ratio[~reachable] = 0.0
    k = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
    flat = int(np.ravel_multi_index(k[:3], reachable.shape))
    return {"ratio_max": float(ratio[k]), "joint": robot.joint_names[k[3]], "command": list(grid[flat][1]),
            "cycles_over_limit": int((ratio.max(axis=-1) > 1.0).sum())}


def _arrays(lib: GaitLibrary) -> dict[str, np.ndarray]:
    return {**{f"axis_{a}": lib.axes[a] for a in AXES}, "reachable": lib.reachable, "contact": lib.contact,
            "joint_names": np.array(lib.meta["joint_names"]), **lib.cycles}


def save(lib: GaitLibrary, path: str | Path) -> Path:
    """Write ``lib`` to ``path`` (.npz) atomically, with a content hash."""
    path = check_writable(path, (".npz",))
    arrays = _arrays(lib)
    meta = {**lib.meta, "content_hash": content_hash(arrays, lib.meta)}
    problem = _problem(arrays, meta)
    if problem:
        raise LibraryError(f"refusing to write {path}: {problem}")
    with atomic_output(path) as tmp, tmp.open("wb") as f:
        np.savez_compressed(f, meta=np.array(json.dumps(meta, sort_keys=True)), **arrays)
    return path


_META_KEYS = ("kind", "format_version", "gaitref_version", "robot", "joint_names", "imitated_joints", "dt", "gait",
              "frames_per_cycle", "unreachable", "build", "content_hash")


def _problem(arrays: dict[str, np.ndarray], meta: dict[str, Any]) -> str | None:
    """Why arrays + meta are not a valid library (None if they are)."""
    missing = [k for k in _META_KEYS if k not in meta]
    if missing:
        return f"metadata lacks {missing}"
    if meta["format_version"] != LIBRARY_VERSION:
        return f"unknown library format_version {meta['format_version']!r} (this gaitref reads {LIBRARY_VERSION})"
    joints = meta["joint_names"]
    if not isinstance(joints, list) or not joints or not all(isinstance(j, str) for j in joints):
        return "metadata 'joint_names' must be a list of names"
    fpc = meta["frames_per_cycle"]
    if not isinstance(fpc, int) or isinstance(fpc, bool) or not 2 <= fpc <= 10_000:
        return f"metadata 'frames_per_cycle' must be a whole number >= 2 (got {fpc!r})"
    want = {*(f"axis_{a}" for a in AXES), "reachable", "contact", "joint_names", *CYCLE_FIELDS}
    if set(arrays) != want:
        return f"arrays must be {sorted(want)} (got {sorted(arrays)})"
    shape = []
    for a in AXES:
        v = arrays[f"axis_{a}"]
        if v.dtype.kind != "f" or v.ndim != 1 or not 1 <= len(v) <= MAX_AXIS_VALUES or not np.all(np.isfinite(v)) \
                or np.any(np.diff(v) <= 0):
            return f"array 'axis_{a}' must hold 1 to {MAX_AXIS_VALUES} finite, strictly increasing values"
        shape.append(len(v))
    shape = tuple(shape)
    r = arrays["reachable"]
    if r.dtype.kind != "b" or r.shape != shape:
        return f"array 'reachable' must be bool of shape {shape}"
    c = arrays["contact"]
    if c.dtype.kind != "b" or c.shape != (fpc, 2):
        return f"array 'contact' must be bool of shape {(fpc, 2)}"
    if arrays["joint_names"].dtype.kind != "U" or list(arrays["joint_names"]) != joints:
        return "array 'joint_names' disagrees with the metadata"
    for name, tail in CYCLE_FIELDS.items():
        a = arrays[name]
        w = shape + (fpc,) + tuple(len(joints) if s == "j" else s for s in tail)
        if a.dtype.kind != "f" or a.shape != w:
            return f"array {name!r} has dtype {a.dtype} shape {a.shape}, expected float of shape {w}"
        if not np.all(np.isfinite(a)):
            return f"array {name!r} contains NaN or infinite values"
    if "content_hash" in meta and meta["content_hash"] != content_hash(arrays, meta):
        return "content hash mismatch: the file was modified or is corrupt"
    return None


def is_library(path: str | Path) -> bool:
    """True if ``path`` is an .npz whose metadata says it is a gait library (cheap; no validation)."""
    try:
        with zipfile.ZipFile(path) as zf:
            if "meta.npy" not in zf.namelist():
                return False
        with np.load(path, allow_pickle=False) as z:
            return json.loads(str(z["meta"])).get("kind") == LIBRARY_KIND
    except Exception:  # noqa: BLE001 - anything unreadable is not a library (load() reports why)
        return False


def load(path: str | Path) -> GaitLibrary:
    """Read and validate a library file; never unpickles; any problem is a one-line LibraryError."""
    from gaitref.authoring.reference import _read_arrays

    path = Path(path)
    if not path.is_file():
        raise LibraryError(f"{path}: no such file")
    try:
        data = _read_arrays(path)
        meta = json.loads(str(data.pop("meta")))
    except Exception as e:  # noqa: BLE001 - untrusted bytes fail in many ways; all mean "corrupt"
        raise LibraryError(f"{path}: not a readable gait library ({e.__class__.__name__}: {e})") from e
    if not isinstance(meta, dict) or meta.get("kind") != LIBRARY_KIND:
        raise LibraryError(f"{path}: not a gait library (a reference? see `gaitref info`)")
    problem = _problem(data, meta)
    if problem:
        raise LibraryError(f"{path}: {problem}")
    return GaitLibrary(axes={a: data[f"axis_{a}"] for a in AXES}, reachable=data["reachable"],
                       cycles={k: data[k] for k in CYCLE_FIELDS}, contact=data["contact"], meta=meta)


def load_with_robot(path: str | Path, robot: str | Path | None = None) -> tuple[Any, Robot]:
    """A reference or a gait library (whichever ``path`` is) and its robot: ``robot`` (name or spec path),
    else the built-in robot the file names; the robot model must be the one the file was made for."""
    from gaitref.authoring import reference
    from gaitref.robot import BUILTIN_ROBOTS, load_robot

    if not is_library(path):
        return reference.load_with_robot(path, robot)
    lib = load(path)
    name = robot if robot is not None else lib.meta["robot"]["name"]
    if robot is None and name not in BUILTIN_ROBOTS:
        raise LibraryError(f"{path}: made for robot {name!r}, which is not built in: pass --robot path/to/spec.toml")
    r = load_robot(name)
    if lib.meta["robot"]["model_hash"] != r.model_hash:
        raise LibraryError(f"{path}: made for another model of {lib.meta['robot']['name']} (model hash differs): "
                           "re-create it with gaitref make --grid")
    if lib.joint_names != r.joint_names:
        raise LibraryError(f"{path}: its joints are not the robot's")
    return lib, r
