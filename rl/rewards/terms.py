"""Reward terms as data: a dict of small pure functions, and per-group scales from the config.

Every term takes a :class:`StepQuantities` of batched arrays and returns ``(N,)`` *unscaled*
values. A :class:`RewardConfig` gives, for each group of Eq. 1 (imitation r^I, performance r^P,
regularisation r^R, other r^O), a mapping term -> scale; a term's reward is
``scale * value * dt`` (the paper's Table 3 multiplies every per-step term by dt), except the
event terms in :data:`EVENT_TERMS` (the fall penalty, the hops), which are ``scale * value``.
:func:`paper_rewards` is Table 3 exactly; :func:`default_rewards` adds the reference's rhythm
(see ``docs/training.md`` for why and what it measured). RBF(x, y, s2) = exp(-|x - y|^2 / s2).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from gaitref.errors import ConfigError
from gaitref.validate import is_number


@dataclass(frozen=True)
class StepQuantities:
    """What the reward terms read, for N environments after one control step.

    Attributes:
        dt: control period [s].
        q, q_ref: imitated joint positions and the reference at the end of the step (N, ni) [rad].
        v_base: base linear velocity in the base frame (N, 3) [m/s].
        w_base: base angular velocity in the base frame (N, 3) [rad/s].
        command: (vx*, vy*, wz*) (N, 3) or (3,) [m/s, m/s, rad/s].
        torque: actuator torques (N, nj) [N m]. qdd: joint accelerations (N, nj) [rad/s^2].
        action, last_action: policy outputs (N, na). height: base height (N,) [m].
        fall_height: [m]. qd: joint velocities (N, nj) [rad/s].
        foot_z, foot_z_ref: sole heights above the floor and the reference's (N, 2) [m].
        contact, contact_ref: feet on the floor and the reference's stance pattern (N, 2) bool.
        foot_xy: the soles' positions on the floor plane (N, 2, 2) [m], world frame.
        foot_slip: each sole's horizontal speed over the step when it was on the floor at both of its ends, else 0
            (N, 2) [m/s] (what the walking criterion's sliding check averages).
        foot_yaw: the soles' yaw angles about the world vertical (N, 2) [rad] (what the next step's ``foot_twist``
            is measured from).
        foot_twist: each sole's yaw rate about the vertical over the step when it was on the floor at both of its ends,
            else 0, as a magnitude (N, 2) [rad/s]: a stance foot spinning on the floor, which ``foot_slip`` (the
            speed of the sole's centre) does not see.
        velocity_cycle_mean: (vx, vy, wz) of the base averaged over the environment's last gait cycle (fewer
            steps early in an episode), base frame (N, 3) [m/s, m/s, rad/s] (:mod:`rl.env.cycle_mean`).
        hops: feet that touched down in this step after an air phase the walking criterion calls a hop, shorter
            than half the reference's swing time (N, 2) bool (:func:`gaitref.simulation.contacts.hops_now`).
        legs_touching: the two legs touch each other (MuJoCo's contacts between a left-leg and a right-leg geom,
            the scene's ``legs_contact`` sensor) (N,) bool.
        servo_load: each servo's motor torque over its continuous torque (N, nj) [-]
            (:meth:`gaitref.robot.Robot.motor_torque`, :attr:`gaitref.robot.Robot.continuous_torque`).
    """

    dt: float
    q: np.ndarray
    q_ref: np.ndarray
    v_base: np.ndarray
    w_base: np.ndarray
    command: np.ndarray
    torque: np.ndarray
    qdd: np.ndarray
    action: np.ndarray
    last_action: np.ndarray
    height: np.ndarray
    fall_height: float
    qd: np.ndarray | None = None
    foot_z: np.ndarray | None = None
    foot_z_ref: np.ndarray | None = None
    contact: np.ndarray | None = None
    contact_ref: np.ndarray | None = None
    servo_load: np.ndarray | None = None
    foot_xy: np.ndarray | None = None
    foot_slip: np.ndarray | None = None
    foot_yaw: np.ndarray | None = None
    foot_twist: np.ndarray | None = None
    velocity_cycle_mean: np.ndarray | None = None
    hops: np.ndarray | None = None
    legs_touching: np.ndarray | None = None


def rbf(x: np.ndarray, y: np.ndarray, sigma2: float) -> np.ndarray:
    """exp(-||x - y||^2 / sigma2) over the last axis (scalars: per element)."""
    d = np.asarray(x, dtype=float) - np.asarray(y, dtype=float)
    return np.exp(-np.sum(d * d, axis=-1) / sigma2)


#: sigma^2 of the foot-height RBF [m^2]: a 2 cm height error on one foot gives exp(-1).
FOOT_HEIGHT_SIGMA2 = 0.02**2


def joint_pos(s: StepQuantities) -> np.ndarray:
    """RBF(q, q^r, 1.5) over the imitated joints (Table 3)."""
    return rbf(s.q, s.q_ref, 1.5)


def foot_height(s: StepQuantities) -> np.ndarray:
    """RBF(z_feet, z_feet^r, 0.02^2): the swing feet follow the reference's lift and clearance."""
    return rbf(s.foot_z, s.foot_z_ref, FOOT_HEIGHT_SIGMA2)


def contact(s: StepQuantities) -> np.ndarray:
    """Fraction of the two feet whose floor contact matches the reference's stance pattern, in [0, 1]."""
    return np.mean(s.contact == s.contact_ref, axis=1)


def _planar_velocity_rbf(v_xy: np.ndarray, command: np.ndarray, sigma2: float) -> np.ndarray:
    """RBF([vx, vy], [vx*, vy*], sigma2) of an (N, 2) base-frame velocity against the (N, 3) or (3,) command."""
    return rbf(v_xy, np.broadcast_to(command, (len(v_xy), 3))[:, :2], sigma2)


def _yaw_rate_rbf(wz: np.ndarray, command: np.ndarray, sigma2: float) -> np.ndarray:
    """RBF(wz, wz*, sigma2) of an (N, 1) yaw rate against the (N, 3) or (3,) command."""
    return rbf(wz, np.broadcast_to(command, (len(wz), 3))[:, 2:3], sigma2)


def lin_vel(s: StepQuantities) -> np.ndarray:
    """RBF([vx, vy], [vx*, vy*], 0.16), base frame (Table 3)."""
    return _planar_velocity_rbf(s.v_base[:, :2], s.command, 0.16)


def ang_vel(s: StepQuantities) -> np.ndarray:
    """RBF(wz, wz*, 2.5) (Table 3)."""
    return _yaw_rate_rbf(s.w_base[:, 2:3], s.command, 2.5)


#: sigma^2 of the fine velocity-tracking RBFs, for command-box training: 0.08 m/s of vx error costs
#: 27 % of ``lin_vel_fine`` (4 % of Table 3's ``lin_vel``), 0.15 rad/s of wz error 20 % of
#: ``ang_vel_fine`` (1 % of ``ang_vel``).
LIN_VEL_FINE_SIGMA2 = 0.02
ANG_VEL_FINE_SIGMA2 = 0.1


def lin_vel_fine(s: StepQuantities) -> np.ndarray:
    """RBF([vx, vy], [vx*, vy*], 0.02), base frame: Table 3's term made eight times sharper."""
    return _planar_velocity_rbf(s.v_base[:, :2], s.command, LIN_VEL_FINE_SIGMA2)


def ang_vel_fine(s: StepQuantities) -> np.ndarray:
    """RBF(wz, wz*, 0.1): Table 3's term made 25 times sharper."""
    return _yaw_rate_rbf(s.w_base[:, 2:3], s.command, ANG_VEL_FINE_SIGMA2)


#: sigma^2 of the gait-cycle mean velocity RBFs: the walking criterion's tolerance (0.05 m/s on vx or vy,
#: 0.1 rad/s on wz) costs exp(-1/2) = 39 % of the term, where it costs Table 3's instantaneous kernels 1.6 % and 0.4 %.
LIN_VEL_CYCLE_SIGMA2 = 0.005
ANG_VEL_CYCLE_SIGMA2 = 0.02


def lin_vel_cycle(s: StepQuantities) -> np.ndarray:
    """RBF(mean [vx, vy], [vx*, vy*], 0.005) over the last gait cycle, base frame: a constant drift, not the sway
    within a step (:mod:`rl.env.cycle_mean`)."""
    return _planar_velocity_rbf(s.velocity_cycle_mean[:, :2], s.command, LIN_VEL_CYCLE_SIGMA2)


def ang_vel_cycle(s: StepQuantities) -> np.ndarray:
    """RBF(mean wz, wz*, 0.02) over the last gait cycle: a steady turn, not the yaw sway of each step."""
    return _yaw_rate_rbf(s.velocity_cycle_mean[:, 2:3], s.command, ANG_VEL_CYCLE_SIGMA2)


#: sigma^2 of the coarse linear-velocity RBF [m^2/s^2]: 1 m/s of error still pays exp(-1) = 37 % of it
#: (Table 3's ``lin_vel`` pays 0.2 %), so a policy far from its target still has a slope to climb.
LIN_VEL_COARSE_SIGMA2 = 1.0


def lin_vel_coarse(s: StepQuantities) -> np.ndarray:
    """RBF([vx, vy], [vx*, vy*], 1.0), base frame: Table 3's term made six times broader."""
    return _planar_velocity_rbf(s.v_base[:, :2], s.command, LIN_VEL_COARSE_SIGMA2)


def torque(s: StepQuantities) -> np.ndarray:
    """|tau|^2 [N^2 m^2]."""
    return np.sum(s.torque**2, axis=1)


def servo_heat(s: StepQuantities) -> np.ndarray:
    """sum_j (motor torque / continuous torque)^2 [-]: the servos' copper losses in units of what each can
    carry continuously (1 per servo at its continuous rating)."""
    return np.sum(s.servo_load**2, axis=1)


def joint_acc(s: StepQuantities) -> np.ndarray:
    """|qdd|^2 [rad^2/s^4]."""
    return np.sum(s.qdd**2, axis=1)


def lin_vel_z(s: StepQuantities) -> np.ndarray:
    """vz^2, base frame [m^2/s^2]."""
    return s.v_base[:, 2] ** 2


def ang_vel_xy(s: StepQuantities) -> np.ndarray:
    """wx^2 + wy^2, base frame [rad^2/s^2]."""
    return np.sum(s.w_base[:, :2] ** 2, axis=1)


def action_rate(s: StepQuantities) -> np.ndarray:
    """|a_t - a_t-1|^2."""
    return np.sum((s.action - s.last_action) ** 2, axis=1)


def feet_slip(s: StepQuantities) -> np.ndarray:
    """sum over the feet of the sole's horizontal speed while it stays on the floor [m/s] (a stance foot that
    slides, spins about its sole or chatters)."""
    return s.foot_slip.sum(axis=1)


def feet_twist(s: StepQuantities) -> np.ndarray:
    """sum over the feet of |yaw rate| of a sole that stays on the floor [rad/s]: a stance foot spinning about the
    vertical, which gives back the turn the swing foot placed (``bench/box_turn.py``'s stance share)."""
    return s.foot_twist.sum(axis=1)


def legs_touch(s: StepQuantities) -> np.ndarray:
    """1 while the two legs touch each other, else 0 [-]: a swing foot that brushes or hooks the stance leg (on
    the command box, 22 of the 24 robots ``bench/box_falls.py`` saw fall had their legs touching in their last
    second; penalised at -1.0 the robots fell more often, ``docs/results/2026-12-24-corners/``)."""
    return s.legs_touching.astype(float)


def hops(s: StepQuantities) -> np.ndarray:
    """Feet that touched down in this step after a hop [count]: a stance foot lifted and put down again sooner
    than half the reference's swing time (what the walking criterion's hop check counts); an event term."""
    return s.hops.sum(axis=1).astype(float)


def fell(s: StepQuantities) -> np.ndarray:
    """1 when the base is below the fall height (the episode then ends), else 0."""
    return (s.height < s.fall_height).astype(float)


Term = Callable[[StepQuantities], np.ndarray]

#: Every term a config may name.
TERMS: dict[str, Term] = {
    "joint_pos": joint_pos, "foot_height": foot_height, "contact": contact,
    "lin_vel": lin_vel, "ang_vel": ang_vel, "lin_vel_fine": lin_vel_fine, "ang_vel_fine": ang_vel_fine,
    "lin_vel_coarse": lin_vel_coarse, "lin_vel_cycle": lin_vel_cycle, "ang_vel_cycle": ang_vel_cycle,
    "torque": torque, "servo_heat": servo_heat,
    "joint_acc": joint_acc, "lin_vel_z": lin_vel_z, "ang_vel_xy": ang_vel_xy,
    "action_rate": action_rate, "feet_slip": feet_slip, "feet_twist": feet_twist, "legs_touch": legs_touch,
    "hops": hops, "fell": fell,
}
#: Terms counted once per event, not per second: their reward is scale * value (no dt).
EVENT_TERMS = frozenset({"fell", "hops"})
#: Terms bounded in [0, 1]: the only ones r^I and r^P may use (Eq. 4: 0 <= r <= R*).
BOUNDED_TERMS = frozenset({"joint_pos", "foot_height", "contact", "lin_vel", "ang_vel", "lin_vel_fine",
                           "ang_vel_fine", "lin_vel_coarse", "lin_vel_cycle", "ang_vel_cycle"})
GROUPS = ("imitation", "performance", "regularization", "other")
#: The groups whose scales a ramp may move during training: r^I and r^P stay fixed, so Eq. 4's bound holds throughout.
RAMP_GROUPS = ("regularization", "other")
#: A ramp: (final scale, start, end [samples]).
Ramp = tuple[float, int, int]


def _parse_ramp(key: Any, value: Any, groups: dict[str, dict[str, float]]) -> Ramp:
    """``value`` of the ramp ``key`` ("group.term") checked against ``groups``' scales, as a :data:`Ramp`."""
    group, _, name = key.partition(".") if isinstance(key, str) else ("", "", "")
    if group not in RAMP_GROUPS or name not in groups[group]:
        raise ConfigError(f"rewards.ramp: {key!r} must name a term of [regularization] or [other] as group.term, "
                          f"e.g. \"other.fell\" (r^I and r^P stay fixed, Eq. 4)")
    if not (isinstance(value, list | tuple) and len(value) == 3 and is_number(value[0]) and math.isfinite(value[0])
            and all(is_number(v) and isinstance(v, int) for v in value[1:]) and 0 <= value[1] < value[2]):
        raise ConfigError(f"rewards.ramp.{key} must be [final scale, start, end]: a finite number and two sample "
                          f"counts with 0 <= start < end (got {value!r})")
    final, start, end = value
    return float(final), start, end


def ramped_scale(scale: float, ramp: Ramp, samples: int) -> float:
    """The scale of a ramped term after ``samples`` samples: ``scale`` up to the ramp's start, its final scale
    from its end on, linear in the samples between."""
    final, start, end = ramp
    f = min(max((samples - start) / (end - start), 0.0), 1.0)
    return scale + f * (final - scale)


def _paper_regularization() -> dict[str, float]:
    return {"torque": -1e-6, "joint_acc": -2e-8, "lin_vel_z": -2e-2, "ang_vel_xy": -2e-2, "action_rate": -1e-4}


@dataclass(frozen=True)
class RewardConfig:
    """Scales of the terms in each group of Eq. 1; see the module docstring.

    r^I and r^P may use only terms bounded in [0, 1] with non-negative scales summing to at most
    1, so that 0 <= r^I, r^P <= R* = 1 dt (Eq. 4), as AdaMimic's Eq. 6 requires.

    ``ramp`` moves scales of r^R and r^O during training: ``"group.term" -> (final scale, start, end)`` [samples];
    the term's scale goes linearly from its group's value to the final one between start and end
    (:meth:`at_samples`; a rewards file's table ``[ramp]``, e.g. ``"other.fell" = [-50.0, 10_000_000, 14_000_000]``).
    """

    imitation: dict[str, float] = field(default_factory=lambda: {"joint_pos": 1.0})
    performance: dict[str, float] = field(default_factory=lambda: {"lin_vel": 0.75, "ang_vel": 0.25})
    regularization: dict[str, float] = field(default_factory=_paper_regularization)
    other: dict[str, float] = field(default_factory=lambda: {"fell": -50.0})
    ramp: dict[str, Ramp] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for group in GROUPS:
            scales = getattr(self, group)
            if not isinstance(scales, dict):
                raise ConfigError(f"rewards.{group} must be a table of term = scale (got {scales!r})")
            for name, scale in scales.items():
                if name not in TERMS:
                    raise ConfigError(f"rewards.{group}: unknown term {name!r} (terms: {', '.join(TERMS)})")
                if not is_number(scale) or not math.isfinite(scale):
                    raise ConfigError(f"rewards.{group}.{name} must be a finite number (got {scale!r})")
        for group in ("imitation", "performance"):
            scales = getattr(self, group)
            if not scales:
                raise ConfigError(f"rewards.{group} needs at least one term")
            bad = [n for n, v in scales.items() if n not in BOUNDED_TERMS or v < 0]
            if bad or sum(scales.values()) > 1.0 + 1e-9:
                raise ConfigError(f"rewards.{group}: terms must be among {sorted(BOUNDED_TERMS)} with scales >= 0 "
                                  f"summing to at most 1, so that 0 <= r <= R* (Eq. 4) (got {scales})")
        if not isinstance(self.ramp, dict):
            raise ConfigError(f"rewards.ramp must be a table of \"group.term\" = [final, start, end] "
                              f"(got {self.ramp!r})")
        groups = {g: getattr(self, g) for g in RAMP_GROUPS}
        object.__setattr__(self, "ramp", {k: _parse_ramp(k, v, groups) for k, v in self.ramp.items()})

    def scale(self, key: str) -> float:
        """The scale of the term ``key`` names as a ramp does (``"group.term"``, e.g. ``"other.fell"``)."""
        group, _, name = key.partition(".")
        return getattr(self, group)[name]

    def at_samples(self, samples: int) -> RewardConfig:
        """The scales after ``samples`` samples of training: every ramped term at :func:`ramped_scale`, no ramps."""
        moved = {g: dict(getattr(self, g)) for g in RAMP_GROUPS}
        for key, ramp in self.ramp.items():
            group, _, name = key.partition(".")
            moved[group][name] = ramped_scale(self.scale(key), ramp, samples)
        return replace(self, ramp={}, **moved)

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {g: dict(getattr(self, g)) for g in GROUPS}
        if self.ramp:
            d["ramp"] = {k: list(v) for k, v in self.ramp.items()}
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> RewardConfig:
        """The config of ``d``; groups it leaves out take the paper's (the dataclass defaults)."""
        return cls().with_groups(d)

    def with_groups(self, d: dict[str, Any]) -> RewardConfig:
        """This config with the groups named in ``d`` replaced whole (a ``--rewards`` file; its ``ramp`` too); the
        others kept."""
        if not isinstance(d, dict) or set(d) - {*GROUPS, "ramp"}:
            raise ConfigError(f"rewards must be a table with the groups {', '.join(GROUPS)} and ramp (got {d!r})")
        return replace(self, **{g: dict(v) if isinstance(v, dict) else v for g, v in d.items()})


def paper_rewards() -> RewardConfig:
    """The paper's Table 3, exactly."""
    return RewardConfig()


def default_rewards() -> RewardConfig:
    """Table 3 plus the reference's rhythm: r^I also rewards the swing feet's heights (half of R*),
    and a fixed-weight r^O term rewards feet whose contacts follow the reference's stance pattern."""
    return RewardConfig(imitation={"joint_pos": 0.5, "foot_height": 0.5},
                        other={"fell": -50.0, "contact": 0.25})


def group_terms(scales: dict[str, float], s: StepQuantities) -> dict[str, np.ndarray]:
    """Each term of a group as its scaled reward (N,)."""
    return {name: scale * TERMS[name](s) * (1.0 if name in EVENT_TERMS else s.dt) for name, scale in scales.items()}


def r_star(dt: float) -> float:
    """R* = 1 dt: the common bound of r^I and r^P."""
    return 1.0 * dt


def with_fine_tracking(rewards: RewardConfig) -> RewardConfig:
    """``rewards`` with half of each velocity term's scale moved to its fine twin (``lin_vel_fine``,
    ``ang_vel_fine``): for training on a command box, where Table 3's broad kernels leave a policy
    content with a constant bias (``docs/parameterized.md``). R* and the other groups are unchanged."""
    perf = dict(rewards.performance)
    for broad, fine in (("lin_vel", "lin_vel_fine"), ("ang_vel", "ang_vel_fine")):
        if broad in perf:
            half = perf[broad] / 2
            perf[broad] = half
            perf[fine] = perf.get(fine, 0.0) + half
    return replace(rewards, performance=perf)
