"""The studio's state and work, without a browser: re-make, check, save, a library's cycles.

Everything the page does goes through :class:`AuthorSession` (and :func:`library_cycle`), so the app is
tested without a browser and the page can only do what ``gaitref make`` and ``gaitref check`` do: the
same :class:`gaitref.authoring.gait.GaitParams`, the same :func:`gaitref.authoring.reference.make_reference`,
the same file. A bad value never raises out of here: it comes back as the one-line message the CLI
would print.
"""

from __future__ import annotations

import math
import shlex
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gaitref.authoring.gait import SHAPE_KEYS, GaitParams
from gaitref.authoring.keyframes import Keyframes, TaskPath, interpolate, plan_keyframes
from gaitref.authoring.reference import Reference, make_reference, reachable_range
from gaitref.errors import GaitrefError, IKError
from gaitref.robot import BUILTIN_ROBOTS, Robot

#: The command components and the gait shape the page edits, in its order, with units.
COMMAND_FIELDS = ("vx", "vy", "wz")
SHAPE_FIELDS = ("step_period", "double_support", "swing_height", "body_height", "foot_spacing")
UNITS = {"vx": "m/s", "vy": "m/s", "wz": "rad/s", "step_period": "s", "double_support": "",
         "swing_height": "m", "body_height": "m", "foot_spacing": "m"}
#: The ``gaitref make`` option of each field.
MAKE_OPTIONS = {"vx": "--vx", "vy": "--vy", "wz": "--wz", "step_period": "--period",
                "double_support": "--double-support", "swing_height": "--swing-height",
                "body_height": "--body-height", "foot_spacing": "--foot-spacing", "cycles": "--cycles"}
#: A joint closer than this to a limit is drawn as at its limit [rad].
LIMIT_MARGIN_RAD = 0.02

assert set(SHAPE_FIELDS) == SHAPE_KEYS


def one_line(err: BaseException) -> str:
    """The message of ``err`` on one line, as the CLI prints it."""
    return " ".join(str(err).split()) or type(err).__name__


@dataclass(frozen=True)
class Authored:
    """One re-make of the reference.

    Attributes:
        params: the gait parameters asked for (None when they were invalid).
        reference: the reference IK solved, or None when it failed.
        path: the keyframed task-space paths (body and soles, quintic Bezier), also when IK failed.
        keyframes: their keyframes (lift-off, apex, touch-down of each foot; body knots).
        error: the one-line message of the failure, or None.
        failed_frame: the first frame IK could not realise, or None.
        at_limit: ``(n, nj)`` True where a joint is within :data:`LIMIT_MARGIN_RAD` of a limit.
        remake_s: wall time of the re-make [s].
    """

    params: GaitParams | None
    reference: Reference | None
    path: TaskPath | None
    keyframes: Keyframes | None
    error: str | None
    failed_frame: int | None
    at_limit: np.ndarray | None
    remake_s: float

    @property
    def ok(self) -> bool:
        return self.reference is not None


@dataclass(frozen=True)
class CheckOutcome:
    """``gaitref check`` of the current reference: its verdict lines, notes, the report and both traces."""

    verdict: str
    control_verdict: str
    notes: list[str]
    report: Any
    reference_trace: Any
    control_trace: Any
    wall_s: float


@dataclass
class AuthorSession:
    """The authoring state of one robot: the command, the gait shape and the last re-make.

    Args:
        robot: the robot authored for.
        robot_arg: how ``gaitref make --robot`` names it (a built-in name or a spec path).
        params: the starting parameters (default: the robot's gait at rest).
    """

    robot: Robot
    robot_arg: str = "mos"
    params: GaitParams | None = None
    authored: Authored | None = field(default=None, init=False)

    def __post_init__(self) -> None:
        if self.params is None:
            self.params = GaitParams.for_robot(self.robot.spec.gait_defaults)
        self.authored = self.remake()

    def values(self) -> dict[str, float]:
        """The current command and shape, field -> value (units in :data:`UNITS`)."""
        return {f: float(getattr(self.params, f)) for f in (*COMMAND_FIELDS, *SHAPE_FIELDS)}

    def remake(self, **changes: Any) -> Authored:
        """Re-make the reference with ``changes`` (fields of :class:`GaitParams`) applied; invalid values
        and unreachable gaits come back as :attr:`Authored.error` and leave the last valid parameters."""
        t0 = time.perf_counter()
        try:
            params = self.params.with_(**changes)
        except (GaitrefError, TypeError, ValueError) as e:
            self.authored = Authored(params=None, reference=None, path=None, keyframes=None, error=one_line(e),
                                     failed_frame=None, at_limit=None, remake_s=time.perf_counter() - t0)
            return self.authored
        self.params = params
        kf = plan_keyframes(params)
        path = interpolate(params, kf)
        try:
            ref = make_reference(self.robot, params, explain=False)
        except IKError as e:
            self.authored = Authored(params=params, reference=None, path=path, keyframes=kf, error=one_line(e),
                                     failed_frame=e.frame, at_limit=None, remake_s=time.perf_counter() - t0)
            return self.authored
        except GaitrefError as e:
            self.authored = Authored(params=params, reference=None, path=path, keyframes=kf, error=one_line(e),
                                     failed_frame=None, at_limit=None, remake_s=time.perf_counter() - t0)
            return self.authored
        q = ref.joint_pos
        at_limit = (q - self.robot.q_min < LIMIT_MARGIN_RAD) | (self.robot.q_max - q < LIMIT_MARGIN_RAD)
        self.authored = Authored(params=params, reference=ref, path=path, keyframes=kf, error=None, failed_frame=None,
                                 at_limit=at_limit, remake_s=time.perf_counter() - t0)
        return self.authored

    def reachable(self, fields: tuple[str, ...] = COMMAND_FIELDS, *, params: GaitParams | None = None,
                  cancelled: Any = None) -> dict[str, tuple[float, float]]:
        """For each of ``fields``, the range IK realises with the other parameters as they are (or as in
        ``params``) (:func:`gaitref.authoring.reference.reachable_range`; NaN where even the anchor fails, or
        once ``cancelled()`` says True). About 0.4 s per field on MOS."""
        params = params if params is not None else self.params
        return {f: reachable_range(self.robot, params, f, cancelled=cancelled) for f in fields}

    def make_command(self, out: str | Path = "ref.npz") -> str:
        """The ``gaitref make`` command that writes the same file as :meth:`save`."""
        parts = ["gaitref", "make", "--robot", self.robot_arg]
        for f in (*COMMAND_FIELDS, *SHAPE_FIELDS):
            parts += [MAKE_OPTIONS[f], f"{float(getattr(self.params, f)):g}"]
        parts += ["--cycles", str(self.params.cycles), "--out", str(out)]
        return shlex.join(parts)

    def save(self, out: str | Path) -> Path:
        """Write the current reference to ``out`` exactly as ``gaitref make`` would (atomically).

        Raises:
            GaitrefError: the output path is not writable, or the current gait has no reference.
        """
        from gaitref.atomic import check_writable
        from gaitref.authoring import reference

        out = check_writable(Path(out).expanduser(), (".npz",))
        if self.authored is None or self.authored.reference is None:
            raise GaitrefError(f"nothing to save: {self.authored.error if self.authored else 'no reference yet'}")
        return reference.save(self.authored.reference, out)

    def check(self, duration_s: float | None = None) -> CheckOutcome:
        """``gaitref check`` of the current reference (open loop, and its first posture held).

        Raises:
            GaitrefError: the current gait has no reference, or the simulation failed.
        """
        from gaitref.simulation.playback import check

        if self.authored is None or self.authored.reference is None:
            raise GaitrefError(f"nothing to check: {self.authored.error if self.authored else 'no reference yet'}")
        t0 = time.perf_counter()
        report, tr, ctrl = check(self.robot, self.authored.reference, duration_s)
        return CheckOutcome(verdict=report.reference_run.verdict, control_verdict=report.control_run.verdict,
                            notes=list(report.notes), report=report, reference_trace=tr, control_trace=ctrl,
                            wall_s=time.perf_counter() - t0)


def robot_argument(name_or_path: str | Path) -> str:
    """How a ``--robot`` option names the robot: a built-in name as given, a spec by its absolute path."""
    s = str(name_or_path)
    return s if s in BUILTIN_ROBOTS else str(Path(s).expanduser().resolve())


def format_range(lo: float, hi: float, unit: str) -> str:
    """``[-0.55, +0.55] m/s``, or ``none`` where nothing is reachable."""
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return "none"
    return f"[{lo:+.2f}, {hi:+.2f}] {unit}".rstrip()

