"""What "walks" means (version 2): the thresholds, the report, and the statistics behind it (no torch).

:class:`WalkCriterion` holds the thresholds, in one place; a policy **walks** when all of its
checks pass, each judged over the robots that never fell:

- no fall, in any robot;
- |vx - vx*| <= max(0.05 m/s, 10 % of |vx*|), and the same for vy;
- **heading:** |wz - wz*| <= max(0.1 rad/s, 10 % of |wz*|) (0.1 rad/s off a straight walk is a circle of
  8 m diameter at 0.4 m/s, where version 1's 0.15 allowed one of 5 m);
- step frequency (steps per second, both feet, from the touch sensors) within +-30 % of the
  reference's (two steps per gait cycle: 1 / step_period);
- mean swing clearance (the highest sole height of each step's swing) >= 50 % of the reference's swing height;
- **alternation:** each foot makes 40-60 % of the steps, and >= 90 % of consecutive steps change foot
  (a one-legged hopper or a limper that steps twice with one foot fails);
- **no hops:** an air phase shorter than half the reference's swing time (step period x (1 - double
  support)) is a hop, not a step (it neither counts as a step nor changes the foot order); hops may
  come at most 0.5 per second per robot (a stance foot lifted for 40 ms is no step);
- **left/right symmetry:** the stance asymmetry index 2 |s_L - s_R| / (s_L + s_R) of the feet's stance
  fractions <= 0.2 (a limper);
- **no sliding:** the mean horizontal speed of a sole while it is on the floor <= 0.05 m/s (a
  shuffler that skates instead of stepping);
- **upright:** the mean |roll| and mean |pitch| of the base <= 0.15 rad (the reference's base is level).

:func:`summarize` turns per-step samples of any number of robots into a :class:`WalkReport`; the
training evaluation (:func:`rl.evaluation.rollout.evaluate_walking`) and the ONNX player
(:mod:`gaitref.deploy.player`) both record those samples and call it.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from gaitref.simulation.contacts import AIRBORNE_SAMPLES, gait_events

#: |force| >= this fraction of the limit counts as saturated (the joint is on its torque-speed envelope).
SATURATION = 0.999


@dataclass(frozen=True)
class WalkCriterion:
    """Thresholds of "walks" (see the module docstring)."""

    velocity_abs_tol: float = 0.05  # [m/s]
    velocity_rel_tol: float = 0.10  # fraction of |v*|
    yaw_rate_abs_tol: float = 0.10  # [rad/s]
    yaw_rate_rel_tol: float = 0.10  # fraction of |wz*|
    step_frequency_rel_tol: float = 0.30  # fraction of the reference's step frequency
    clearance_ratio: float = 0.50  # fraction of the reference's swing height
    foot_share_min: float = 0.40  # each foot's share of the steps is in [min, 1 - min]
    alternation_min: float = 0.90  # share of consecutive steps that change foot
    hop_fraction: float = 0.50  # an air phase shorter than this fraction of the reference's swing time is a hop
    hop_rate_max_hz: float = 0.50  # hops per second per robot
    stance_asymmetry_max: float = 0.20  # left/right symmetry index of the stance fractions
    stance_slip_max_mps: float = 0.05  # mean horizontal sole speed on the floor [m/s]
    tilt_max_rad: float = 0.15  # mean |roll| and mean |pitch| of the base [rad]

    #: The criterion's version, recorded with every verdict (``walking.json``).
    VERSION = 2

    def velocity_tol(self, commanded: float) -> float:
        """Allowed |v - v*| [m/s] for a commanded component v*."""
        return max(self.velocity_abs_tol, self.velocity_rel_tol * abs(commanded))

    def yaw_rate_tol(self, commanded: float) -> float:
        """Allowed |wz - wz*| [rad/s] for a commanded yaw rate wz*."""
        return max(self.yaw_rate_abs_tol, self.yaw_rate_rel_tol * abs(commanded))


@dataclass
class WalkReport:
    """Result of one deterministic evaluation (see :func:`evaluate_walking`).

    Velocities are means over time and the environments that did not fall, in the base frame.
    ``mechanical_power_w`` is the mean of sum |tau_j qd_j| over the joints (positive and negative work
    both cost a servo); ``cost_of_transport`` = power / (m g |v_xy|), dimensionless (NaN without the
    mass or when standing); ``stance_asymmetry`` is the left/right symmetry index 2 |s_L - s_R| /
    (s_L + s_R) of the two feet's stance-time fractions (0: symmetric), mean over robots that never fell.
    Over the robots that never fell: ``left_step_share`` the left foot's share of the steps,
    ``alternation`` the share of consecutive steps that change foot, ``hop_rate_hz`` hops per second per
    robot, ``stance_slip_mps`` the mean horizontal sole speed on the floor [m/s], ``mean_abs_roll_rad`` and
    ``mean_abs_pitch_rad`` the base's mean |roll| and |pitch| [rad] (NaN where nothing was measured).
    """

    seconds: float
    envs: int
    falls: int
    target: list[float]
    achieved: list[float]
    step_frequency_hz: float
    reference_step_frequency_hz: float
    swing_clearance_m: float
    reference_swing_height_m: float
    double_support_fraction: float
    imitation_rms_rad: float
    envelope_fraction: float
    mean_abs_torque_nm: float
    peak_joint_speed_ratio: float
    walks: bool
    mechanical_power_w: float = 0.0
    cost_of_transport: float = float("nan")
    stance_asymmetry: float = float("nan")
    left_step_share: float = float("nan")
    alternation: float = float("nan")
    hop_rate_hz: float = 0.0
    stance_slip_mps: float = float("nan")
    mean_abs_roll_rad: float = float("nan")
    mean_abs_pitch_rad: float = float("nan")
    failed_checks: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def judge(report: WalkReport, criterion: WalkCriterion) -> list[str]:
    """The checks of ``criterion`` that ``report`` fails, each with its own message (empty: it walks)."""
    c, failed = criterion, []
    t, a = report.target, report.achieved
    if report.falls:
        failed.append(f"{report.falls} of {report.envs} fell")
    for i, name in enumerate(("vx", "vy")):
        tol = c.velocity_tol(t[i])
        if not abs(a[i] - t[i]) <= tol:
            failed.append(f"{name} {a[i]:+.3f} m/s vs {t[i]:+.3f} (tolerance {tol:.3f})")
    tol = c.yaw_rate_tol(t[2])
    if not abs(a[2] - t[2]) <= tol:
        failed.append(f"heading: wz {a[2]:+.3f} rad/s vs {t[2]:+.3f} (tolerance {tol:.2f})")
    f_ref = report.reference_step_frequency_hz
    if not abs(report.step_frequency_hz - f_ref) <= c.step_frequency_rel_tol * f_ref:
        failed.append(f"step frequency {report.step_frequency_hz:.2f} Hz vs the reference's {f_ref:.2f} Hz "
                      f"(+-{c.step_frequency_rel_tol * 100:.0f} %)")
    need = c.clearance_ratio * report.reference_swing_height_m
    if not report.swing_clearance_m >= need:
        failed.append(f"swing clearance {report.swing_clearance_m * 1000:.0f} mm < {need * 1000:.0f} mm")
    share = report.left_step_share
    if not c.foot_share_min <= share <= 1.0 - c.foot_share_min:
        failed.append(f"alternation: the left foot makes {share * 100:.0f} % of the steps (allowed "
                      f"{c.foot_share_min * 100:.0f}-{(1 - c.foot_share_min) * 100:.0f} %)")
    if not report.alternation >= c.alternation_min:
        failed.append(f"alternation: {report.alternation * 100:.0f} % of consecutive steps change foot "
                      f"(< {c.alternation_min * 100:.0f} %)")
    if not report.hop_rate_hz <= c.hop_rate_max_hz:
        failed.append(f"hops: {report.hop_rate_hz:.2f} per second (short air phases, not steps; <= "
                      f"{c.hop_rate_max_hz:g})")
    if not report.stance_asymmetry <= c.stance_asymmetry_max:
        failed.append(f"left/right symmetry: stance asymmetry {report.stance_asymmetry:.2f} > "
                      f"{c.stance_asymmetry_max:g}")
    if not report.stance_slip_mps <= c.stance_slip_max_mps:
        failed.append(f"sliding: the feet move {report.stance_slip_mps * 100:.1f} cm/s on the floor "
                      f"(<= {c.stance_slip_max_mps * 100:.0f})")
    for name, value in (("roll", report.mean_abs_roll_rad), ("pitch", report.mean_abs_pitch_rad)):
        if not value <= c.tilt_max_rad:
            failed.append(f"upright: mean |{name}| {value:.3f} rad > {c.tilt_max_rad:g}")
    return failed


@dataclass
class Samples:
    """Per-control-step records of ``N`` robots over ``T`` steps (what :func:`summarize` reads).

    Attributes:
        velocity: ``(T, N, 3)`` base-frame vx [m/s], vy [m/s], wz [rad/s].
        contact: ``(T, N, 2)`` feet on the floor (left, right).
        foot_height: ``(T, N, 2)`` sole heights [m].
        imitation_err2: ``(T, N)`` mean squared joint error to the reference over the imitated joints [rad^2].
        at_envelope: ``(T, N)`` some servo at its torque limit.
        abs_torque: ``(T, N)`` mean |torque| over the joints [N m].
        power: ``(T, N)`` mechanical power sum |tau qd| over the joints [W].
        speed_ratio: ``(T, N)`` largest |joint speed| / no-load speed.
        valid: ``(T, N)`` the robot had not fallen by the end of the step.
        foot_xy: ``(T, N, 2, 2)`` sole positions in the horizontal plane, world frame [m].
        tilt: ``(T, N, 2)`` base roll and pitch [rad].
    """

    velocity: np.ndarray
    contact: np.ndarray
    foot_height: np.ndarray
    imitation_err2: np.ndarray
    at_envelope: np.ndarray
    abs_torque: np.ndarray
    speed_ratio: np.ndarray
    valid: np.ndarray
    power: np.ndarray
    foot_xy: np.ndarray
    tilt: np.ndarray

    def record(self, k: int, *, up: np.ndarray, v_base: np.ndarray, w_base: np.ndarray, contact: np.ndarray,
               foot_z: np.ndarray, q: np.ndarray, q_ref: np.ndarray, torque: np.ndarray, torque_limit: np.ndarray,
               qd: np.ndarray, v_max: np.ndarray, foot_xy: np.ndarray, base_quat_wxyz: np.ndarray) -> None:
        """Store step ``k`` of every robot: ``up`` (N,) not fallen yet; base-frame velocities (N, 3);
        contacts and sole heights (N, 2); imitated joints and their reference (N, ni) [rad]; torques,
        their limits [N m], joint speeds and no-load speeds [rad/s] (N, nj); sole positions (N, 2, 2)
        [m] and the base orientation (N, 4), world frame."""
        self.valid[k] = up
        self.foot_xy[k] = foot_xy
        self.tilt[k] = roll_pitch(base_quat_wxyz)
        self.velocity[k] = np.concatenate([v_base[:, :2], w_base[:, 2:3]], axis=1)
        self.contact[k] = contact
        self.foot_height[k] = foot_z
        self.imitation_err2[k] = np.mean((q - q_ref) ** 2, axis=1)
        self.at_envelope[k] = np.any(np.abs(torque) >= SATURATION * torque_limit, axis=1)
        self.abs_torque[k] = np.mean(np.abs(torque), axis=1)
        self.power[k] = np.sum(np.abs(torque * qd), axis=1)
        self.speed_ratio[k] = np.max(np.abs(qd) / v_max, axis=1)

    def since(self, k: int) -> Samples:
        """The samples from step ``k`` on (a robot that fell before ``k`` stays invalid: validity is
        cumulative)."""
        return Samples(**{f: getattr(self, f)[k:] for f in self.__dataclass_fields__})

    def until(self, k: int) -> Samples:
        """The first ``k`` steps."""
        return Samples(**{f: getattr(self, f)[:k] for f in self.__dataclass_fields__})

    @classmethod
    def empty(cls, steps: int, n: int) -> Samples:
        z = np.zeros
        return cls(velocity=z((steps, n, 3)), contact=z((steps, n, 2), dtype=bool), foot_height=z((steps, n, 2)),
                   imitation_err2=z((steps, n)), at_envelope=z((steps, n), dtype=bool), abs_torque=z((steps, n)),
                   speed_ratio=z((steps, n)), valid=z((steps, n), dtype=bool), power=z((steps, n)),
                   foot_xy=z((steps, n, 2, 2)), tilt=z((steps, n, 2)))


def check_name(message: str) -> str:
    """The short name of one of :func:`judge`'s messages: ``falls`` for the fall count ("3 of 16 fell"), else the
    message's first word ("vx", "heading", "step", "hops", "sliding", ...), for tables of failed checks."""
    return "falls" if message.endswith("fell") else message.split(":")[0].split(" ")[0]


def roll_pitch(quat_wxyz: np.ndarray) -> np.ndarray:
    """``(N, 2)`` roll and pitch [rad] (the z-y-x Euler angles' x and y) of ``(N, 4)`` orientations."""
    w, x, y, z = np.moveaxis(np.asarray(quat_wxyz, dtype=float), -1, 0)
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    return np.stack([roll, pitch], axis=-1)


def step_air_samples(*, dt: float, step_period_s: float, double_support: float,
                     criterion: WalkCriterion | None = None) -> int:
    """The fewest control samples [-] of an air phase that the walking criterion counts as a step: a shorter
    one is a hop (``hop_fraction`` of the reference's swing time, step period x (1 - double support))."""
    c = criterion or WalkCriterion()
    swing_s = step_period_s * (1.0 - double_support)
    return max(AIRBORNE_SAMPLES, int(np.ceil(c.hop_fraction * swing_s / dt - 1e-9)))


def summarize(samples: Samples, *, dt: float, target: np.ndarray, step_period_s: float, swing_height_m: float,
              double_support: float, criterion: WalkCriterion | None = None,
              mass_kg: float | None = None) -> WalkReport:
    """The :class:`WalkReport` of recorded samples: velocities over the steps each robot was up, gait
    statistics over the robots that never fell, and the verdict of ``criterion``; ``step_period_s``,
    ``swing_height_m`` and ``double_support`` are the reference's gait (its swing time, step period x
    (1 - double support), sets what counts as a hop); ``mass_kg`` (the robot's total mass) gives the
    cost of transport."""
    criterion = criterion or WalkCriterion()
    s = samples
    steps, n = s.valid.shape
    ok = s.valid[-1] if steps else np.ones(n, dtype=bool)  # up the whole time
    min_step = step_air_samples(dt=dt, step_period_s=step_period_s, double_support=double_support,
                                criterion=criterion)
    counts, hops, peaks, order = gait_events(s.contact[:, ok], s.foot_height[:, ok], min_step)
    valid = s.valid
    achieved = (s.velocity * valid[:, :, None]).sum(axis=(0, 1)) / max(1, int(valid.sum()))
    any_valid = bool(valid.any())
    report = WalkReport(
        seconds=steps * dt, envs=n, falls=int((~ok).sum()), target=[float(x) for x in target],
        achieved=[float(x) for x in achieved],
        step_frequency_hz=float(counts.mean() / (steps * dt)) if ok.any() else 0.0,
        reference_step_frequency_hz=1.0 / step_period_s,
        swing_clearance_m=float(np.mean(peaks)) if peaks else 0.0, reference_swing_height_m=swing_height_m,
        double_support_fraction=float(s.contact[:, ok].all(axis=2).mean()) if ok.any() else 0.0,
        imitation_rms_rad=float(np.sqrt(s.imitation_err2[valid].mean())) if any_valid else float("nan"),
        envelope_fraction=float(s.at_envelope[valid].mean()) if any_valid else 0.0,
        mean_abs_torque_nm=float(s.abs_torque[valid].mean()) if any_valid else 0.0,
        peak_joint_speed_ratio=float(s.speed_ratio[valid].max()) if any_valid else 0.0,
        walks=False,
    )
    if any_valid:
        report.mechanical_power_w = float(s.power[valid].mean())
        speed = float(np.hypot(achieved[0], achieved[1]))
        if mass_kg and speed > 1e-3:
            report.cost_of_transport = report.mechanical_power_w / (mass_kg * 9.81 * speed)
    if ok.any() and steps:
        stance = s.contact[:, ok].mean(axis=0)  # (n_ok, 2) stance-time fraction per foot
        total = stance.sum(axis=1)
        index = np.where(total > 0, 2.0 * np.abs(stance[:, 0] - stance[:, 1]) / np.maximum(total, 1e-9), 0.0)
        report.stance_asymmetry = float(index.mean())
        lefts = sum(o.count(0) for o in order)
        n_steps = sum(len(o) for o in order)
        changes = sum(sum(a != b for a, b in zip(o, o[1:], strict=False)) for o in order)
        pairs = sum(max(0, len(o) - 1) for o in order)
        report.left_step_share = lefts / n_steps if n_steps else float("nan")
        report.alternation = changes / pairs if pairs else float("nan")
        report.hop_rate_hz = float(hops.mean() / (steps * dt))
        if steps > 1:  # a sole on the floor at two consecutive samples: how fast it moved [m/s]
            on = s.contact[1:, ok] & s.contact[:-1, ok]
            speed = np.linalg.norm(np.diff(s.foot_xy[:, ok], axis=0), axis=-1) / dt
            report.stance_slip_mps = float(speed[on].mean()) if on.any() else float("nan")
        tilt = np.abs(s.tilt[:, ok])
        report.mean_abs_roll_rad, report.mean_abs_pitch_rad = (float(v) for v in tilt.mean(axis=(0, 1)))
    report.failed_checks = judge(report, criterion)
    report.walks = not report.failed_checks
    return report
