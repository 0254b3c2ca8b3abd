"""Commands for training one policy on a box of (vx, vy, wz): sampling, and each command's reference cycle.

:class:`CommandBox` draws a command per environment, uniformly in the box, with a share of zero
commands (stand and step in place) (or, under ``sampling="focus"``, leaning toward the commands the policy does
not yet track, :mod:`rl.env.command_focus`; with ``edges``, a share of each axis's draws on its nearest bound), and
turns commands into the per-environment reference cycle
that the environment imitates: the gait library's multilinear blend at equal phase
(:meth:`gaitref.authoring.library.GaitLibrary.blend`; a command beyond the reachable box imitates the nearest
reachable reference, :meth:`~gaitref.authoring.library.GaitLibrary.reference_commands`: on the box's edge, or
under ``reach="grid"`` as far toward it as the library's grid holds references), with the base
velocities expressed in each frame's heading frame, as the reference state initialisation needs them.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from gaitref.authoring.library import AXES, UNITS, GaitLibrary, box_speed_demand, format_box, in_heading_frame
from gaitref.errors import ConfigError
from gaitref.robot import Robot
from rl.env.command_focus import TrackingFocus

#: A command box: (lo, hi) per axis vx [m/s], vy [m/s], wz [rad/s].
Box = tuple[tuple[float, float], tuple[float, float], tuple[float, float]]


def parse_box(text: str) -> Box:
    """``"vx=-0.3:0.5,vy=-0.15:0.15,wz=-0.8:0.8"`` -> ((lo, hi) per axis); axes left out are (0, 0);
    ``axis=value`` fixes one."""
    out: dict[str, tuple[float, float]] = {}
    for part in filter(None, (p.strip() for p in text.split(","))):
        m = re.fullmatch(r"(vx|vy|wz)=([^=]+)", part)
        if not m:
            raise ConfigError(f"--commands: {part!r} is not axis=lo:hi or axis=value (axes vx, vy, wz)")
        axis, spec = m.groups()
        try:
            nums = [float(x) for x in spec.split(":")]
        except ValueError:
            raise ConfigError(f"--commands: {part!r}: not numbers") from None
        if len(nums) == 1:
            nums = nums * 2
        if len(nums) != 2 or not all(math.isfinite(x) for x in nums) or nums[0] > nums[1]:
            raise ConfigError(f"--commands: {part!r} must be lo:hi with lo <= hi, or one value")
        if axis in out:
            raise ConfigError(f"--commands: axis {axis} given twice")
        out[axis] = (nums[0], nums[1])
    if not out:
        raise ConfigError("--commands: give at least one axis, e.g. vx=-0.3:0.5")
    return tuple(out.get(a, (0.0, 0.0)) for a in AXES)  # type: ignore[return-value]


def check_box(box: Box, lib: GaitLibrary, library_reach: str = "box") -> str | None:
    """A ConfigError unless ``box`` lies inside the library's grid; returns a note when part of it lies
    beyond the reachable box (those commands imitate the nearest reachable reference,
    :meth:`gaitref.authoring.library.GaitLibrary.reference_commands`), else None."""
    for k, a in enumerate(AXES):
        vals = lib.axes[a]
        lo, hi = box[k]
        if lo < vals[0] - 1e-9 or hi > vals[-1] + 1e-9:
            raise ConfigError(f"--commands {a} in [{lo:+g}, {hi:+g}] {UNITS[a]} exceeds the library's {a} range "
                              f"[{vals[0]:+g}, {vals[-1]:+g}]; reachable box: {format_box(lib.reachable_box())}")
    reach = lib.reachable_box()
    if reach is None:
        raise ConfigError("the library has no reachable grid point")
    beyond = [f"{a} in [{lo:+g}, {hi:+g}]" for (lo, hi), a in zip(box, AXES, strict=True)
              if lo < reach[a][0] - 1e-9 or hi > reach[a][1] + 1e-9]
    if not beyond:
        return None
    where = ("the nearest reachable casual reference on the box's edge" if library_reach == "box" else
             "the library's casual reference farthest toward them (--reach grid)")
    return (f"the command box leaves the library's reachable box ({format_box(reach)}) for {', '.join(beyond)}: "
            f"commands there imitate {where}")


def servo_speed_note(box: Box, lib: GaitLibrary, robot: Robot) -> str | None:
    """A note when some of ``lib``'s reachable grid cycles inside ``box`` ask a joint for more than its speed
    limit (a servo's no-load speed, where it has no torque left: :func:`gaitref.authoring.library.box_speed_demand`),
    else None. Such a reference cannot be followed by the servos, whatever the policy learns."""
    d = box_speed_demand(lib, robot, box)
    if not d.over_limit:
        return None
    return (f"{d.over_limit} of the library's {d.cycles} reachable cycles inside the command box ask some joint for "
            f"more than its speed limit (median {d.median_ratio:.0%}, highest {d.max_ratio:.0%}), where a servo "
            "has no torque left; a lower swing, shorter double support or lower body asks less "
            "(bench/cycle_demand.py, docs/parameterized.md)")


@dataclass(frozen=True)
class ReferenceCycles:
    """Per-environment reference cycles of ``F`` frames for ``M`` commands.

    Attributes: joint_pos, joint_vel ``(M, F, nj)``; foot_z ``(M, F, 2)`` sole heights [m];
    base_z ``(M, F)`` [m]; base_lin_vel, base_ang_vel ``(M, F, 3)`` in each frame's heading frame.
    """

    joint_pos: np.ndarray
    joint_vel: np.ndarray
    foot_z: np.ndarray
    base_z: np.ndarray
    base_lin_vel: np.ndarray
    base_ang_vel: np.ndarray


class CommandBox:
    """Command sampling in a box and the library's cycle for each command (see the module docstring)."""

    def __init__(self, lib: GaitLibrary, box: Box, *, zero_fraction: float, library_reach: str = "box",
                 sampling: str = "uniform", focus: float = 1.0, edges: float = 0.0) -> None:
        check_box(box, lib)
        self.lib, self.box, self.zero_fraction, self.library_reach = lib, box, zero_fraction, library_reach
        self.edges = edges
        self._lo = np.array([b[0] for b in box])
        self._hi = np.array([b[1] for b in box])
        #: Under ``sampling = "focus"``: the cells' tracking and the sampling by it (:mod:`rl.env.command_focus`).
        self.focus = TrackingFocus(self._lo, self._hi, focus=focus) if sampling == "focus" else None

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``(n, 3)`` commands: uniform in the box (under ``focus``, by its cells' tracking); then, per axis the box
        spans, an ``edges`` share of them on that axis's bound nearest the drawn value (the box's faces, edges and
        corners, which uniform draws all but miss and a map of the box scores); a ``zero_fraction`` share are
        (0, 0, 0) when the box holds it."""
        if self.focus is not None:
            c = self.focus.sample(rng, n)
        else:
            c = self._lo + (self._hi - self._lo) * rng.random((n, 3))
        if self.edges > 0:
            snap = (rng.random((n, 3)) < self.edges) & (self._hi > self._lo)
            nearest = np.where(c < (self._lo + self._hi) / 2, self._lo, self._hi)
            c = np.where(snap, nearest, c)
        if np.all(self._lo <= 0) and np.all(self._hi >= 0):
            c[rng.random(n) < self.zero_fraction] = 0.0
        return c

    def cycles(self, commands: np.ndarray) -> ReferenceCycles:
        """The reference cycle of each command (library blend), velocities in each frame's heading frame."""
        names = ("joint_pos", "joint_vel", "foot_pos", "base_pos", "base_yaw", "base_lin_vel", "base_ang_vel")
        b = self.lib.blend(self.lib.reference_commands(commands, reach=self.library_reach), names=names)
        return ReferenceCycles(
            joint_pos=b["joint_pos"], joint_vel=b["joint_vel"], foot_z=b["foot_pos"][..., 2],
            base_z=b["base_pos"][..., 2],
            base_lin_vel=in_heading_frame(b["base_yaw"], b["base_lin_vel"]),
            base_ang_vel=in_heading_frame(b["base_yaw"], b["base_ang_vel"]),
        )


def check_source(path: object, is_library: bool, commands: object) -> None:
    """A :class:`ConfigError` unless a gait library (the file at ``path``, ``is_library``) goes with a box of
    ``commands`` and a single reference with none (checked before anything else about the training)."""
    if is_library and commands is None:
        raise ConfigError(f"{path} is a gait library: pass --commands (the box of commands to learn)")
    if not is_library and commands is not None:
        raise ConfigError("--commands needs a gait library (gaitref make --grid ... --out lib.npz), not a reference")
