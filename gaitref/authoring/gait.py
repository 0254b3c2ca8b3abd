"""Gait parameters: the command and the few numbers that shape a casual reference."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields, replace
from typing import Any

from gaitref.errors import GaitParamError
from gaitref.validate import is_number, number_problem

#: Sample period of references [s]: the paper's 50 Hz policy rate.
REFERENCE_DT = 0.02
#: Sane upper bounds of the parameters (a reference is a few seconds of walking, not a day).
MAX_SPEED = 10.0  # [m/s]
MAX_YAW_RATE = 10.0  # [rad/s]
MAX_STEP_PERIOD = 5.0  # [s]
MAX_LENGTH = 10.0  # [m]
MAX_CYCLES = 1000
MAX_FRAMES = 90_000  # 30 minutes at 50 Hz


#: The gait's shape, which every robot's spec gives (``[gait]``, or its geometry).
SHAPE_KEYS = frozenset({"step_period", "double_support", "swing_height", "body_height", "foot_spacing"})


@dataclass(frozen=True, kw_only=True)
class GaitParams:
    """A commanded walk and the shape of its casual reference. Validated on construction.

    The shape (step period, double support, swing and body height, foot spacing) has no default here: it is
    the robot's, from its spec's ``[gait]`` (:meth:`for_robot`; MOS's in ``robots/mos/mos.toml``).

    Attributes:
        vx: commanded forward velocity in the body frame [m/s].
        vy: commanded lateral (leftward) velocity in the body frame [m/s].
        wz: commanded yaw rate [rad/s].
        step_period: duration of one step [s]; a gait cycle is two steps.
        double_support: fraction of a step with both feet on the ground, in [0, 0.8].
        swing_height: apex of the swing foot above the ground [m].
        body_height: base (trunk) height above the ground, fixed for the whole walk [m].
        foot_spacing: lateral distance between the two sole centres [m].
        cycles: number of gait cycles (two steps each); the first step is a half step.
        dt: sample period of the reference [s].
    """

    vx: float = 0.0
    vy: float = 0.0
    wz: float = 0.0
    step_period: float
    double_support: float
    swing_height: float
    body_height: float
    foot_spacing: float
    cycles: int = 10
    dt: float = REFERENCE_DT

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if not is_number(v) or not math.isfinite(v):
                raise GaitParamError(f"{f.name} must be a finite number (got {v!r})")
        checks = (
            number_problem("vx", self.vx, -MAX_SPEED, MAX_SPEED, why="m/s; no casual reference is that fast"),
            number_problem("vy", self.vy, -MAX_SPEED, MAX_SPEED, why="m/s; no casual reference is that fast"),
            number_problem("wz", self.wz, -MAX_YAW_RATE, MAX_YAW_RATE, why="rad/s"),
            number_problem("step_period", self.step_period, 0.0, MAX_STEP_PERIOD, lo_open=True, why="s"),
            number_problem("double_support", self.double_support, 0.0, 0.8),
            number_problem("swing_height", self.swing_height, 0.0, MAX_LENGTH, lo_open=True, why="m"),
            number_problem("body_height", self.body_height, 0.0, MAX_LENGTH, lo_open=True, why="m"),
            number_problem("foot_spacing", self.foot_spacing, 0.0, MAX_LENGTH, lo_open=True, why="m"),
            number_problem("cycles", self.cycles, 2, MAX_CYCLES, integer=True),
        )
        for problem in checks:
            if problem:
                raise GaitParamError(problem)
        if self.dt <= 0 or self.dt > self.step_period / 4:
            raise GaitParamError(f"dt must be in (0, step_period/4] s (got {self.dt})")
        if self.n_frames > MAX_FRAMES:
            raise GaitParamError(f"the reference would have {self.n_frames} frames, more than {MAX_FRAMES} "
                                 f"({MAX_FRAMES * self.dt / 60:.0f} minutes): use fewer --cycles or a shorter --period")
        per_cycle = 2 * self.step_period / self.dt
        if abs(per_cycle - round(per_cycle)) > 1e-6:
            lo = math.floor(per_cycle) * self.dt / 2
            hi = math.ceil(per_cycle) * self.dt / 2
            raise GaitParamError(
                f"step_period {self.step_period} s is not a multiple of dt/2 = {self.dt / 2:g} s, so the gait "
                f"cycle cannot be sampled exactly; use {lo:g} or {hi:g}"
            )

    @property
    def cycle_period(self) -> float:
        """Duration of one gait cycle (two steps) [s]."""
        return 2.0 * self.step_period

    @property
    def single_support_time(self) -> float:
        """Swing duration of one step [s]."""
        return self.step_period * (1.0 - self.double_support)

    @property
    def frames_per_cycle(self) -> int:
        return round(self.cycle_period / self.dt)

    @property
    def n_frames(self) -> int:
        return self.frames_per_cycle * int(self.cycles)

    @property
    def duration(self) -> float:
        """Length of the reference [s]."""
        return self.n_frames * self.dt

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    def with_(self, **changes: Any) -> GaitParams:
        """A copy with some fields changed (validated)."""
        return replace(self, **changes)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> GaitParams:
        """Build from a dict; unknown keys are errors."""
        names = {f.name for f in fields(cls)}
        unknown = set(d) - names
        if unknown:
            raise GaitParamError(f"unknown gait parameters {sorted(unknown)} (valid: {sorted(names)})")
        missing = sorted(SHAPE_KEYS - set(d))
        if missing:
            raise GaitParamError(f"gait parameters {missing} are missing (the robot's [gait] gives them)")
        return cls(**d)

    @classmethod
    def for_robot(cls, gait_defaults: dict[str, float], **overrides: Any) -> GaitParams:
        """Parameters from a robot's ``[gait]`` defaults, with ``None`` overrides ignored."""
        values = dict(gait_defaults)
        values.update({k: v for k, v in overrides.items() if v is not None})
        return cls.from_dict(values)
