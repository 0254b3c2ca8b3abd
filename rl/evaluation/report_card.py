"""The deploy report card: a trained policy through the conditions a real robot brings, one verdict each.

``gaitref eval RUN --deploy`` runs the run's deterministic policy, :data:`gaitref.defaults.VERDICT_ROBOTS`
robots x :data:`gaitref.defaults.VERDICT_SECONDS` each (from the whole cycle, as every reported verdict),
under each condition of :data:`CONDITIONS`, and judges each by the walking criterion (version 2,
:mod:`gaitref.criterion`):

- the training physics, ``gaitref play``'s sim-to-sim physics (2.5 ms, 50 solver iterations), a second
  identified servo model (BAM's m6 friction, :mod:`gaitref.servos`; skipped when the robot names no servo);
- floor friction 0.5 and 1.5, link masses -10 % and +10 %, action latency 10 and 20 ms, observation noise
  (the run's training noise, or legged_gym's level where it trained without);
- a push of :data:`PUSH_NS` from the front, the back and the side at :data:`PUSH_AT_S`: no robot may fall, and
  the criterion is judged from :data:`RECOVERY_S` after the push on (tracking recovered within 2 s);
- a start from standing still, judged from :data:`RECOVERY_S` on;
- **servo load** (:func:`servo_load`, in the training physics): for each servo the share of time at its
  torque-speed envelope (the PD clipped at full duty), its RMS motor torque against its continuous rating, and
  its peak speed against its no-load speed. The bounds (:data:`LOAD_BOUNDS`): RMS motor torque <= the
  continuous torque, ROBOTIS's 20 % of the stall torque (more heats the motor: its current, and so its
  heat, grow with the torque); at the envelope <= 10 % of the time (there the servo has no torque left to
  reject a disturbance, and it draws near-stall current); peak speed <= 100 % of the no-load speed (beyond
  it the motor is back-driven and the firmware cannot track).

The card passes only when every row passes (:attr:`ReportCard.passed`); ``gaitref eval --deploy`` exits 3
otherwise, so a team can gate a hardware session on it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from gaitref.defaults import VERDICT_ROBOTS, VERDICT_SECONDS
from gaitref.robot import Robot
from gaitref.servos import variant
from rl.env.mimic import MimicEnv
from rl.env.randomization import RandomizationConfig, robust_randomization
from rl.evaluation.policy import evaluation_env_config
from rl.evaluation.robustness import PolicyUnderTest, push_once
from rl.evaluation.rollout import WalkReport, evaluate_walking

#: Push impulse [N s], when it comes [s], and how long the robot has to recover its tracking [s].
PUSH_NS = 1.0
PUSH_AT_S = 4.0
RECOVERY_S = 2.0

#: Servo-load bounds (see the module docstring for why).
LOAD_BOUNDS = {"rms_over_continuous": 1.0, "envelope_share": 0.10, "speed_over_no_load": 1.0}

#: Torque at or above this share of the stall torque counts as at the envelope.
ENVELOPE_SHARE = 0.99


@dataclass
class CardRow:
    """One condition's result: its name, what it is, the verdict and the one-line reason, the figures."""

    name: str
    condition: str
    passed: bool | None  # None: not applicable (skipped)
    line: str
    figures: dict[str, Any] = field(default_factory=dict)


@dataclass
class ReportCard:
    """Every row of a run's deploy report card (see the module docstring)."""

    run: str
    robots: int
    seconds: float
    rows: list[CardRow]

    @property
    def passed(self) -> bool:
        """Every applicable row passed."""
        return all(r.passed is not False for r in self.rows)

    @property
    def failed(self) -> list[CardRow]:
        return [r for r in self.rows if r.passed is False]

    def to_dict(self) -> dict[str, Any]:
        return {"run": self.run, "robots": self.robots, "seconds": self.seconds, "passed": self.passed,
                "rows": [asdict(r) for r in self.rows]}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> ReportCard:
        """Inverse of :meth:`to_dict` (a card's JSON, to redraw its picture)."""
        return cls(run=d["run"], robots=int(d["robots"]), seconds=float(d["seconds"]),
                   rows=[CardRow(**r) for r in d["rows"]])


def _walk_line(rep: WalkReport) -> str:
    vx, vy, wz = rep.achieved
    head = f"vx {vx:+.3f} vy {vy:+.3f} wz {wz:+.3f}, {rep.step_frequency_hz:.2f} steps/s, {rep.falls} fell"
    return head if rep.walks else f"{head}; {rep.failed_checks[0] if rep.failed_checks else 'does not walk'}"


def _walk_row(name: str, condition: str, rep: WalkReport) -> CardRow:
    return CardRow(name=name, condition=condition, passed=rep.walks, line=_walk_line(rep), figures=rep.to_dict())


def _m6_robot(robot: Robot) -> Robot | None:
    """The robot with each named servo replaced by its BAM m6-friction variant (None: it names none)."""
    groups, changed = [], False
    for g in robot.spec.actuators:
        other = variant(g.servo, "-m6") if g.servo is not None else None
        changed |= other is not None
        groups.append(replace(g, servo=other) if other is not None else g)
    return Robot(replace(robot.spec, actuators=tuple(groups))) if changed else None


class _LoadMeter:
    """A ``frame_callback`` that accumulates each joint's motor torque and speed over the robots still up."""

    def __init__(self, env: MimicEnv) -> None:
        nj = env.robot.nj
        self.sum_sq, self.at_env, self.n = np.zeros(nj), np.zeros(nj), 0
        self.peak = np.zeros(nj)
        self.up = np.ones(env.num_envs, dtype=bool)

    def __call__(self, env: MimicEnv, k: int) -> None:
        s = env.last_quantities
        self.up &= env._qpos[:, 2] >= env.robot.spec.fall_height
        if not self.up.any():
            return
        tau, qd = s.torque[self.up], s.qd[self.up]
        motor = env.robot.motor_torque(tau, qd)
        self.sum_sq += (motor ** 2).sum(axis=0)
        self.at_env += (np.abs(tau) >= ENVELOPE_SHARE * env.robot.tau_max).sum(axis=0)
        self.peak = np.maximum(self.peak, np.abs(qd).max(axis=0))
        self.n += int(self.up.sum())


def servo_load(meter: _LoadMeter, robot: Robot) -> CardRow:
    """The servo-load row from a meter's sums (the bounds of :data:`LOAD_BOUNDS`)."""
    n = max(1, meter.n)
    rms = np.sqrt(meter.sum_sq / n)
    continuous = robot.continuous_torque
    ratio = {"rms_over_continuous": rms / continuous, "envelope_share": meter.at_env / n,
             "speed_over_no_load": meter.peak / robot.v_max}
    worst = {k: int(np.argmax(v)) for k, v in ratio.items()}
    over = [k for k, v in ratio.items() if v[worst[k]] > LOAD_BOUNDS[k]]
    names = robot.joint_names
    parts = [f"RMS {ratio['rms_over_continuous'][worst['rms_over_continuous']]:.0%} of continuous "
             f"({names[worst['rms_over_continuous']]})",
             f"at the envelope {ratio['envelope_share'][worst['envelope_share']]:.0%} "
             f"({names[worst['envelope_share']]})",
             f"peak speed {ratio['speed_over_no_load'][worst['speed_over_no_load']]:.0%} of no-load "
             f"({names[worst['speed_over_no_load']]})"]
    line = ", ".join(parts) + (f"; over the bound: {', '.join(over)}" if over else "")
    figures = {"bounds": LOAD_BOUNDS, "joints": list(names), "rms_motor_torque_nm": rms.tolist(),
               "continuous_torque_nm": continuous.tolist(),
               **{k: v.tolist() for k, v in ratio.items()}}
    return CardRow(name="servo load", condition="training physics: RMS motor torque / continuous (20 % of stall), "
                   "time at the envelope, peak speed / no-load", passed=not over, line=line, figures=figures)


def _noise(p: PolicyUnderTest) -> tuple[dict[str, float], str]:
    trained = p.cfg.env.randomization.obs_noise
    if trained:
        return dict(trained), "the run's training noise"
    return dict(robust_randomization().obs_noise), "legged_gym's level (the run trained without noise)"


#: The conditions, in the card's order: (name, what it is).
CONDITIONS = (
    ("training physics", "the physics the policy trained in, no randomisation"),
    ("sim-to-sim physics", "gaitref play's physics: 2.5 ms step, 50 solver iterations"),
    ("servos: BAM m6 friction", "each servo's second identified friction model (Stribeck peak, viscous)"),
    ("floor friction 0.5", "a slippery floor (training: 1.0)"),
    ("floor friction 1.5", "a grippy floor"),
    ("link masses -10 %", "every link's mass and inertia x 0.9"),
    ("link masses +10 %", "every link's mass and inertia x 1.1"),
    ("latency 10 ms", "actions applied 10 ms late"),
    ("latency 20 ms", "actions applied 20 ms late"),
    ("observation noise", "uniform noise on the actor's observation"),
    ("push front", f"{PUSH_NS:g} N s at the base from the front at {PUSH_AT_S:g} s"),
    ("push back", f"{PUSH_NS:g} N s from the back"),
    ("push side", f"{PUSH_NS:g} N s from the side"),
    ("start from standing", "every velocity zero at the start; judged from 2 s on"),
    ("servo load", "see servo_load"),
)


def report_card(run: str | Path, *, robots: int = VERDICT_ROBOTS, seconds: float = VERDICT_SECONDS,
                ref_path: str | Path | None = None, progress: Callable[[str], None] | None = None) -> ReportCard:
    """The deploy report card of ``run`` (see the module docstring), its reference from ``ref_path`` (default:
    the one the run records); ``progress(name)`` before each row."""
    from gaitref.deploy.player import SIM_TO_SIM_PHYSICS
    from rl.runs.folder import run_physics

    p = PolicyUnderTest.load(run, ref_path)
    physics = run_physics(p.saved)
    seed = p.cfg.seed

    def env(rnd: RandomizationConfig | None = None, *, robot: Robot | None = None, phys: Any = None) -> MimicEnv:
        return MimicEnv(robot or p.robot, p.ref, evaluation_env_config(p.cfg.env, robots, seconds, rnd), seed=seed,
                        physics=phys or physics)

    def walk(e: MimicEnv, **kw: Any) -> WalkReport:
        return evaluate_walking(e, p.policy, seconds, seed=seed, **kw)

    rows: list[CardRow] = []
    desc = dict(CONDITIONS)
    scale = min(1.0, seconds / VERDICT_SECONDS)  # shorter cards (tests) push and judge proportionally earlier

    def step(name: str) -> str:
        if progress is not None:
            progress(name)
        return desc[name]

    e = env()
    meter = _LoadMeter(e)
    rows.append(_walk_row("training physics", step("training physics"), walk(e, frame_callback=meter)))
    rows.append(_walk_row("sim-to-sim physics", step("sim-to-sim physics"), walk(env(phys=SIM_TO_SIM_PHYSICS))))
    m6 = _m6_robot(p.robot)
    what = step("servos: BAM m6 friction")
    if m6 is None:
        rows.append(CardRow("servos: BAM m6 friction", what, None, "skipped: the robot spec names no servo model"))
    else:
        rows.append(_walk_row("servos: BAM m6 friction", what, walk(env(robot=m6))))
    for name, rnd in (("floor friction 0.5", RandomizationConfig(floor_friction=(0.5, 0.5))),
                      ("floor friction 1.5", RandomizationConfig(floor_friction=(1.5, 1.5))),
                      ("link masses -10 %", RandomizationConfig(link_mass_scale=(0.9, 0.9))),
                      ("link masses +10 %", RandomizationConfig(link_mass_scale=(1.1, 1.1))),
                      ("latency 10 ms", RandomizationConfig(latency_s=(0.01, 0.01))),
                      ("latency 20 ms", RandomizationConfig(latency_s=(0.02, 0.02)))):
        rows.append(_walk_row(name, step(name), walk(env(rnd))))
    noise, where = _noise(p)
    rows.append(_walk_row("observation noise", f"{step('observation noise')}: {where}",
                          walk(env(RandomizationConfig(obs_noise=noise)))))
    for direction in ("front", "back", "side"):
        name = f"push {direction}"
        rows.append(_walk_row(name, step(name), _pushed(env(), walk, direction, scale)))
    rows.append(_walk_row("start from standing", step("start from standing"),
                          walk(env(), at_rest=True, judged_from_s=RECOVERY_S * scale)))
    step("servo load")
    rows.append(servo_load(meter, p.robot))
    return ReportCard(run=str(run), robots=robots, seconds=seconds, rows=rows)


def _pushed(e: MimicEnv, walk: Callable[..., WalkReport], direction: str, scale: float = 1.0) -> WalkReport:
    """Every robot pushed once with :data:`PUSH_NS` from ``direction`` (base frame, at the base) at
    :data:`PUSH_AT_S`; judged from :data:`RECOVERY_S` after it, every fall counted (both times x ``scale``)."""
    return walk(e, frame_callback=push_once(e, PUSH_NS, direction, PUSH_AT_S * scale),
                judged_from_s=(PUSH_AT_S + RECOVERY_S) * scale)


def plot_card(card: ReportCard, path: Path) -> None:
    """A PNG of the card: one row per condition, green (pass), red (fail) or grey (skipped)."""
    import matplotlib

    matplotlib.use("Agg")
    import textwrap

    import matplotlib.pyplot as plt

    n = len(card.rows)
    fig, ax = plt.subplots(figsize=(14, 0.5 * n + 1.0))
    ax.set_xlim(0, 1)
    ax.set_ylim(0, n)
    ax.axis("off")
    for i, r in enumerate(card.rows):
        y = n - 1 - i
        color = {True: "#2e7d32", False: "#c62828", None: "#9e9e9e"}[r.passed]
        ax.add_patch(plt.Rectangle((0, y + 0.08), 0.008, 0.84, color=color))
        ax.text(0.015, y + 0.5, r.name, va="center", fontsize=9, weight="bold")
        ax.text(0.2, y + 0.5, {True: "PASS", False: "FAIL", None: "skip"}[r.passed], va="center", fontsize=9,
                color=color, weight="bold")
        ax.text(0.245, y + 0.5, "\n".join(textwrap.wrap(r.line, 125)), va="center", fontsize=8)
    verdict = "READY FOR HARDWARE" if card.passed else f"NOT READY: {len(card.failed)} of {n} rows fail"
    ax.set_title(f"deploy report card: {Path(card.run).name} ({card.robots} robots x {card.seconds:g} s): {verdict}",
                 fontsize=10, loc="left")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
