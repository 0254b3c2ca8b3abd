"""Domain randomisation: per-environment physics, latency, observation noise and pushes.

Every value is drawn per environment from the environment's seeded generator, uniformly in a
configured range, and redrawn whenever that environment resets; a range of (1, 1) (scales) or 0
(amplitudes) switches a kind off, and :class:`RandomizationConfig`'s defaults switch everything
off (the paper's setting). Model parameters go through ``mujoco.batch.Batch.expand``, which gives
each simulation its own copy of a model field; fields that ``mj_setConst`` reads (masses, centres
of mass, armature) are followed by ``Batch.set_const`` for the environments that changed.

What each kind changes (MuJoCo field):
- ``floor_friction``: the floor's sliding friction (``geom_friction``; the floor has contact priority,
  so its friction is the contact's).
- ``link_mass_scale``: every link's mass and inertia by one factor per link (``body_mass``,
  ``body_inertia``); ``base_com_offset_m``: the base link's centre of mass (``body_ipos``).
- ``kp_scale``, ``kd_scale``: the position servos' gains (``actuator_gainprm``, ``actuator_biasprm``).
- ``motor_strength_scale``: stall torque and back-EMF damping together, so the no-load speed stays
  (``actuator_forcerange``, ``dof_damping``).
- ``joint_friction_scale``, ``armature_scale``: ``dof_frictionloss``, ``dof_armature``.
- ``latency_s``: the joint targets reach the servos this much later, in physics steps.
- ``obs_noise``: uniform noise of the given amplitude on named actor observation terms (the
  critic's privileged copy stays clean).
- ``push_interval_s``, ``push_velocity_mps``: on average every interval, a push that changes the
  base's horizontal velocity by up to the given speed in a random direction (legged_gym's pushes).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields
from typing import Any

import mujoco
import numpy as np

from gaitref.errors import ConfigError
from gaitref.validate import is_number, unknown_keys_problem

#: Ranges of the scale factors [-] and amplitudes that a config may ask for.
MAX_SCALE = 10.0
MAX_FRICTION = 10.0
MAX_LATENCY_S = 0.2
MAX_COM_OFFSET_M = 0.5
MAX_PUSH_MPS = 10.0

#: Each range's physical bounds: name -> (lowest, whether the lowest itself is excluded, highest, unit, why).
#: Masses, inertias, gains, motor strength, armature and floor friction must stay positive for the physics to
#: mean anything (a robot of no mass, a servo of no stiffness); dry friction may vanish.
_RANGES: dict[str, tuple[float, bool, float, str, str]] = {
    "link_mass_scale": (0.0, True, MAX_SCALE, "[-]", "link masses and inertias must stay positive"),
    "kp_scale": (0.0, True, MAX_SCALE, "[-]", "servo stiffness must stay positive"),
    "kd_scale": (0.0, True, MAX_SCALE, "[-]", "servo damping must stay positive"),
    "motor_strength_scale": (0.0, True, MAX_SCALE, "[-]", "stall torque must stay positive"),
    "joint_friction_scale": (0.0, False, MAX_SCALE, "[-]", "dry friction cannot be negative"),
    "armature_scale": (0.0, True, MAX_SCALE, "[-]", "armature keeps the servos stable at the physics step"),
    "floor_friction": (0.0, True, MAX_FRICTION, "[-]", "a frictionless floor cannot be walked on"),
    "latency_s": (0.0, False, MAX_LATENCY_S, "s", "the control loop holds the targets of up to "
                  f"{MAX_LATENCY_S:g} s"),
}


def _range_problem(name: str, value: Any) -> str | None:
    lo, lo_open, hi, unit, why = _RANGES[name]
    if (not isinstance(value, tuple) or len(value) != 2 or not all(is_number(v) for v in value)
            or not all(math.isfinite(v) for v in value)):
        return f"randomization {name} must be a range [low, high] of two numbers (got {value!r})"
    a, b = value
    if not ((lo < a) if lo_open else (lo <= a)) or not a <= b <= hi:
        return (f"randomization {name} must satisfy {lo:g} {'<' if lo_open else '<='} low <= high <= {hi:g} {unit}: "
                f"{why} (got [{a:g}, {b:g}])")
    return None


def _amount_problem(name: str, value: Any, hi: float, unit: str) -> str | None:
    if not is_number(value) or not math.isfinite(value) or not 0.0 <= value <= hi:
        return f"randomization {name} must be a number in [0, {hi}] {unit} (got {value!r})"
    return None


@dataclass(frozen=True)
class RandomizationConfig:
    """Domain randomisation ranges (see the module docstring); the defaults switch it all off.

    Attributes:
        floor_friction: floor sliding friction [-], or None to keep the scene's.
        link_mass_scale: factor on each link's mass and inertia [-].
        base_com_offset_m: base centre of mass shifted by up to this along each axis [m].
        kp_scale, kd_scale: factors on the servo gains [-].
        motor_strength_scale: factor on stall torque and back-EMF damping [-].
        joint_friction_scale, armature_scale: factors on joint dry friction and armature [-].
        latency_s: action latency [s], rounded to whole physics steps.
        obs_noise: actor observation term name -> uniform noise amplitude in that term's units.
        push_interval_s: mean time between pushes [s] (0: no pushes).
        push_velocity_mps: largest horizontal base velocity change of a push [m/s].
    """

    floor_friction: tuple[float, float] | None = None
    link_mass_scale: tuple[float, float] = (1.0, 1.0)
    base_com_offset_m: float = 0.0
    kp_scale: tuple[float, float] = (1.0, 1.0)
    kd_scale: tuple[float, float] = (1.0, 1.0)
    motor_strength_scale: tuple[float, float] = (1.0, 1.0)
    joint_friction_scale: tuple[float, float] = (1.0, 1.0)
    armature_scale: tuple[float, float] = (1.0, 1.0)
    latency_s: tuple[float, float] = (0.0, 0.0)
    obs_noise: dict[str, float] = field(default_factory=dict)
    push_interval_s: float = 0.0
    push_velocity_mps: float = 0.0

    def __post_init__(self) -> None:
        problems = [_range_problem(n, getattr(self, n)) for n in _RANGES
                    if n != "floor_friction" or self.floor_friction is not None]
        problems += [
            _amount_problem("base_com_offset_m", self.base_com_offset_m, MAX_COM_OFFSET_M, "m"),
            _amount_problem("push_interval_s", self.push_interval_s, 3600.0, "s"),
            _amount_problem("push_velocity_mps", self.push_velocity_mps, MAX_PUSH_MPS, "m/s"),
        ]
        if not isinstance(self.obs_noise, dict):
            problems.append(f"randomization obs_noise must be a table of term = amplitude (got {self.obs_noise!r})")
        else:  # the term names are checked against the observation by the environment
            problems += [_amount_problem(f"obs_noise {k}", v, 100.0, "(the term's units)")
                         for k, v in self.obs_noise.items()]
        problems = [p for p in problems if p]
        if problems:
            raise ConfigError("; ".join(problems))

    @property
    def enabled(self) -> bool:
        """Whether anything is randomised."""
        return self != RandomizationConfig()

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in d.items()}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> RandomizationConfig:
        """Inverse of :meth:`to_dict`; unknown keys are errors."""
        if not isinstance(d, dict):
            raise ConfigError(f"randomization must be a table of settings (got {type(d).__name__})")
        problem = unknown_keys_problem("randomization", d, {f.name for f in fields(cls)})
        if problem:
            raise ConfigError(problem)
        return cls(**{k: (tuple(v) if isinstance(v, list) else v) for k, v in d.items()})


def robust_randomization() -> RandomizationConfig:
    """Ranges for a transfer (legged_gym's and MuJoCo Playground's usual magnitudes, scaled to a small
    servo humanoid): friction 0.4-1.25, +-10 % masses and gains, 1 cm base CoM, 0-20 ms latency,
    legged_gym's noise scales, pushes of up to 0.4 m/s every 5 s on average."""
    return RandomizationConfig(
        floor_friction=(0.4, 1.25), link_mass_scale=(0.9, 1.1), base_com_offset_m=0.01,
        kp_scale=(0.9, 1.1), kd_scale=(0.8, 1.2), motor_strength_scale=(0.9, 1.1),
        joint_friction_scale=(0.5, 1.5), armature_scale=(0.8, 1.2), latency_s=(0.0, 0.02),
        obs_noise={"base_ang_vel": 0.2, "projected_gravity": 0.05, "joint_pos": 0.01, "joint_vel": 1.5},
        push_interval_s=5.0, push_velocity_mps=0.4,
    )


class Randomizer:
    """Applies a :class:`RandomizationConfig` to a ``mujoco.batch.Batch`` (one draw per environment).

    Args:
        batch: the simulations; their model fields are expanded only for the kinds switched on.
        model: the nominal model (the source of every scaled value).
        cfg: the ranges.
        index: the scene's ids (base body, floor geom, the joints' actuators and dofs).
        timestep: the physics step [s] (latency is a whole number of them).
        rng: the environment's generator (determinism under its seed).
    """

    def __init__(self, batch: Any, model: mujoco.MjModel, cfg: RandomizationConfig, *, index: Any,
                 timestep: float, rng: np.random.Generator) -> None:
        self.cfg, self.model, self.batch, self.rng = cfg, model, batch, rng
        self.base_body, self.floor_geom = index.base_body, index.floor_geom
        self.actuators, self.dofs = np.asarray(index.actuator), np.asarray(index.dof)
        self.timestep = timestep
        self._fields: dict[str, np.ndarray] = {}
        self.latency_steps = np.zeros(batch.nsim, dtype=np.int64)
        #: the values drawn, per environment, by kind (for tests and reports)
        self.values: dict[str, np.ndarray] = {}

    def _field(self, name: str) -> np.ndarray:
        if name not in self._fields:
            self._fields[name] = self.batch.expand(name)
        return self._fields[name]

    def _uniform(self, key: str, rng_range: tuple[float, float], ids: np.ndarray, cols: tuple[int, ...] = (), *,
                 identity: float | None = 1.0) -> np.ndarray | None:
        """Draw ``(len(ids), *cols)`` values and record them under ``key``; None if the range is the single
        value ``identity`` (the kind is off)."""
        lo, hi = rng_range
        if identity is not None and lo == hi == identity:
            return None
        v = self.rng.uniform(lo, hi, size=(len(ids), *cols))
        self.values.setdefault(key, np.full((self.batch.nsim, *cols), np.nan))[ids] = v
        return v

    def resample(self, ids: np.ndarray) -> None:
        """Draw new values for environments ``ids`` and write them into their models."""
        cfg, m = self.cfg, self.model
        ids = np.asarray(ids, dtype=np.int64)
        if len(ids) == 0 or not cfg.enabled:
            return
        const = False
        if cfg.floor_friction is not None:
            f = self._uniform("floor_friction", cfg.floor_friction, ids, identity=None)
            self._field("geom_friction")[ids, self.floor_geom, 0] = f
        s = self._uniform("link_mass_scale", cfg.link_mass_scale, ids, (m.nbody - 1,))
        if s is not None:
            self._field("body_mass")[ids, 1:] = m.body_mass[1:] * s
            self._field("body_inertia")[ids, 1:] = m.body_inertia[1:] * s[:, :, None]
            const = True
        if cfg.base_com_offset_m > 0:
            c = cfg.base_com_offset_m
            off = self._uniform("base_com_offset_m", (-c, c), ids, (3,), identity=None)
            self._field("body_ipos")[ids, self.base_body] = m.body_ipos[self.base_body] + off
            const = True
        a, nj = self.actuators, len(self.actuators)
        kp = self._uniform("kp_scale", cfg.kp_scale, ids, (nj,))
        kd = self._uniform("kd_scale", cfg.kd_scale, ids, (nj,))
        if kp is not None or kd is not None:
            kp = np.ones((len(ids), nj)) if kp is None else kp
            kd = np.ones((len(ids), nj)) if kd is None else kd
            gain, bias = self._field("actuator_gainprm"), self._field("actuator_biasprm")
            gain[np.ix_(ids, a, [0])] = (m.actuator_gainprm[a, 0] * kp)[:, :, None]
            bias[np.ix_(ids, a, [1])] = (m.actuator_biasprm[a, 1] * kp)[:, :, None]
            bias[np.ix_(ids, a, [2])] = (m.actuator_biasprm[a, 2] * kd)[:, :, None]
        ms = self._uniform("motor_strength_scale", cfg.motor_strength_scale, ids, (nj,))
        if ms is not None:
            self._field("actuator_forcerange")[np.ix_(ids, a)] = m.actuator_forcerange[a] * ms[:, :, None]
            self._field("dof_damping")[np.ix_(ids, self.dofs)] = m.dof_damping[self.dofs] * ms
        jf = self._uniform("joint_friction_scale", cfg.joint_friction_scale, ids, (nj,))
        if jf is not None:
            self._field("dof_frictionloss")[np.ix_(ids, self.dofs)] = m.dof_frictionloss[self.dofs] * jf
        arm = self._uniform("armature_scale", cfg.armature_scale, ids, (nj,))
        if arm is not None:
            self._field("dof_armature")[np.ix_(ids, self.dofs)] = m.dof_armature[self.dofs] * arm
            const = True
        if cfg.latency_s[1] > 0:
            lat = self._uniform("latency_s", cfg.latency_s, ids, identity=None)
            self.latency_steps[ids] = np.round(lat / self.timestep).astype(np.int64)
        if const:
            self.batch.set_const(ids)

    def observation_noise(self, name: str, shape: tuple[int, ...]) -> np.ndarray | None:
        """Uniform noise for actor term ``name`` (None where the term has none)."""
        amp = self.cfg.obs_noise.get(name, 0.0)
        if amp <= 0:
            return None
        return self.rng.uniform(-amp, amp, size=shape)

    def pushes(self, dt: float) -> tuple[np.ndarray, np.ndarray] | None:
        """Environments pushed this control step and their world-frame horizontal velocity changes [m/s]."""
        cfg = self.cfg
        if cfg.push_interval_s <= 0 or cfg.push_velocity_mps <= 0:
            return None
        hit = np.flatnonzero(self.rng.random(self.batch.nsim) < dt / cfg.push_interval_s)
        if len(hit) == 0:
            return None
        angle = self.rng.uniform(0, 2 * np.pi, size=len(hit))
        speed = self.rng.uniform(0, cfg.push_velocity_mps, size=len(hit))
        return hit, np.stack([np.cos(angle), np.sin(angle)], axis=1) * speed[:, None]
