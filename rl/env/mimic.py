"""The AdaMimic training environment: N MuJoCo simulations stepped by ``mujoco.batch.Batch``.

Implements rsl-rl-lib 5.x's ``VecEnv``. Same scene and control as ``gaitref check``: the policy
outputs joint targets at 50 Hz (``offset + action_scale * action``, the offset being the nominal posture
or, with ``action_offset = "reference"``, the reference's joint positions at the phase), PD at 200 Hz (4
substeps) within the servo torque-speed envelope, legs colliding with each other. The reference
plays cyclically by phase: its steady cycle is looped, and each episode starts at a random phase
in the reference's state (reference state initialisation). An episode ends when the base drops
below the fall height (the ``fell`` term, -50 in the paper, reported as a failure) or after
``episode_s`` (reported as a time-out). A simulation MuJoCo reports as diverged counts as a fall;
a non-finite reward from a finite state is an error that names the term. With
``EnvConfig.randomization`` (:mod:`rl.env.randomization`), each environment gets its own physics,
action latency, observation noise and pushes, redrawn at every reset.

The actor's observation is built by :func:`gaitref.deploy.policy_file.actor_observation`, the same
function every player of the exported policy uses; the critic's adds :data:`PRIVILEGED_TERMS`. The layout
in ``policy.json`` comes from the same lists.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import mujoco
import numpy as np
import torch
from mujoco import batch as mjbatch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from gaitref.authoring.library import GaitLibrary
from gaitref.authoring.reference import Reference
from gaitref.criterion import step_air_samples
from gaitref.deploy.policy_file import ACTOR_TERMS, actor_observation, actor_term_sizes, zero_action_targets
from gaitref.errors import ConfigError, GaitrefError
from gaitref.robot import Robot
from gaitref.rotations import quat_rotate_inverse
from gaitref.simulation.contacts import hops_now
from gaitref.simulation.scene import PhysicsConfig, SceneIndex, build_model, place_on_floor, set_state
from gaitref.simulation.timing import (
    at_phase,
    at_phase_each,
    compared_frame,
    next_clock_rate,
    start_rates,
    target_frame,
)
from rl.config import EnvConfig
from rl.env.cadence import reference_for_target
from rl.env.command_focus import SETTLE_S, segment_tracked
from rl.env.commands import CommandBox
from rl.env.cycle_mean import CycleMean
from rl.env.randomization import Randomizer
from rl.rewards import terms as R
from rl.rewards.weights import parse_weighting

ACTION_CLIP = 100.0  # legged_gym's clip_actions


class RewardError(GaitrefError):
    """A reward term produced NaN or infinity from a finite simulation state (a bug in the term)."""


@dataclass(frozen=True)
class ObsTerm:
    """One named block of an observation: ``size(env)`` columns computed by ``fn(env)`` -> (N, size)."""

    name: str
    size: Callable[[MimicEnv], int]
    fn: Callable[[MimicEnv], np.ndarray]


#: The actor's observation (group ``policy``), in order, is the policy file's ``ACTOR_TERMS`` (and ``clock_rate``
#: under the steered clock): :func:`gaitref.deploy.policy_file.actor_observation` builds them here and in every
#: player.
#: The critic's privileged terms, after the actor's (group ``critic``; the actor never sees them).
PRIVILEGED_TERMS: tuple[ObsTerm, ...] = (
    ObsTerm("base_lin_vel", lambda e: 3, lambda e: quat_rotate_inverse(e._qpos[:, 3:7], e._qvel[:, :3])),
    ObsTerm("base_height", lambda e: 1, lambda e: e._qpos[:, 2:3]),
    ObsTerm("reference_joint_pos", lambda e: len(e.imitated), lambda e: e.ref_q(e.phase())[:, e.imitated]),
)


@dataclass(frozen=True)
class ObsLayout:
    """Names and sizes of the observation blocks, in order (the actor's :data:`ACTOR_TERMS`; the critic's those
    and :data:`PRIVILEGED_TERMS`)."""

    actor: tuple[tuple[str, int], ...]
    critic: tuple[tuple[str, int], ...]

    def size(self, group: str) -> int:
        return sum(n for _, n in getattr(self, group))


def _planar_velocity(v_base: np.ndarray, w_base: np.ndarray) -> np.ndarray:
    """(N, 3): (vx [m/s], vy [m/s], wz [rad/s]) of the base, base frame: what the walking criterion averages."""
    return np.concatenate([v_base[:, :2], w_base[:, 2:3]], axis=1)


def _empty_step_means() -> dict[str, float]:
    return {"performance": 0.0, "imitation": 0.0, "omega": 0.0, "encouraged": 0.0, "discouraged": 0.0,
            "vx": 0.0, "vy": 0.0, "wz": 0.0, "clock_rate": 0.0, "steps": 0}


class MimicEnv(VecEnv):
    """AdaMimic walking environment on a reference, or on a gait library and a command box (see the
    module docstring)."""

    def __init__(self, robot: Robot, ref: Reference | GaitLibrary, cfg: EnvConfig, *, seed: int = 0,
                 physics: PhysicsConfig | None = None, device: str = "cpu") -> None:
        self.library = ref if isinstance(ref, GaitLibrary) else None
        if (self.library is None) != (cfg.commands is None):
            raise ConfigError("a command box (--commands) goes with a gait library (gaitref make --grid), and a "
                              "library with a command box")
        if tuple(ref.joint_names) != robot.joint_names:
            raise GaitrefError("reference joint names do not match the robot")
        physics = physics or PhysicsConfig()
        physics = replace(physics, solver=cfg.solver, solver_iterations=cfg.solver_iterations,
                          ls_iterations=min(physics.ls_iterations, max(cfg.solver_iterations, 4)))
        if abs(physics.control_dt - ref.dt) > 1e-9:
            raise GaitrefError(f"reference dt {ref.dt} s differs from the control period {physics.control_dt} s")
        self.robot, self.ref, self.cfg, self.physics = robot, ref, cfg, physics
        self.rewards = cfg.rewards
        self.device = device
        self.num_envs = cfg.num_envs
        #: the policy has one more action than joint targets: the learned or steered clock's (``EnvConfig.clock``)
        self.has_clock_action = cfg.clock in ("learned", "steered")
        #: the steered clock's rate is a state: observed (``clock_rate``), moved by the action, drawn at resets
        self.steered_clock = cfg.clock == "steered"
        self.actor_terms: tuple[str, ...] = ACTOR_TERMS + (("clock_rate",) if self.steered_clock else ())
        #: the steered clock's rate at non-random starts (the training loop moves it to its critic's choice)
        self.clock_start_rate = float(cfg.clock_start_rate)
        self.num_actions = robot.nj + (1 if self.has_clock_action else 0)
        self.dt = physics.control_dt
        self.max_episode_length = int(round(cfg.episode_s / self.dt))
        self.weighting = parse_weighting(cfg.weighting)
        self.command = np.asarray(cfg.target, dtype=float)
        self.rng = np.random.default_rng(seed)

        self.model = build_model(robot, physics)
        self.index = SceneIndex(self.model, robot)
        self.batch = mjbatch.Batch(self.model, nsim=self.num_envs, nthread=cfg.threads)
        self._qpos, self._qvel = self.batch.bind("qpos"), self.batch.bind("qvel")
        self._ctrl, self._force = self.batch.bind("ctrl"), self.batch.bind("actuator_force")
        self._sensordata, self._site_xpos = self.batch.bind("sensordata"), self.batch.bind("site_xpos")
        self._site_xmat = self.batch.bind("site_xmat")
        names = set(self.actor_terms)
        unknown = sorted(set(cfg.randomization.obs_noise) - names)
        if unknown:
            raise ConfigError(f"randomization obs_noise: unknown observation terms {unknown} "
                              f"(terms: {', '.join(self.actor_terms)})")
        self.randomizer = Randomizer(self.batch, self.model, cfg.randomization, index=self.index,
                                     timestep=physics.timestep, rng=self.rng)
        latency = cfg.randomization.latency_s[1]
        if 0 < latency < physics.timestep / 2:
            raise ConfigError(f"randomization latency_s up to {latency:g} s rounds to no delay at the "
                              f"{physics.timestep * 1000:g} ms physics step: use 0 or at least "
                              f"{physics.timestep / 2:g} s")
        # joint targets of the last control steps, newest first (for action latency)
        max_lag = int(np.ceil(round(latency / physics.timestep) / physics.substeps))
        self._target_history = np.zeros((max_lag + 1, cfg.num_envs, robot.nj))

        self.box: CommandBox | None = None
        if self.library is None:
            # the gait statistics and the walking criterion measure against the reference as given
            self.step_period_s, self.swing_height_m = ref.gait.step_period, ref.gait.swing_height
            self.double_support = ref.gait.double_support
            ref = self.ref = reference_for_target(robot, ref, cfg.target, cfg.cadence)
            #: Step period of the rhythm imitated [s] (shorter than step_period_s under cadence "target").
            self.imitated_step_period_s = ref.gait.step_period
            start, stop = ref.meta["steady_cycle"]
            self.cycle_q = ref.joint_pos[start:stop]  # (fpc, nj)
            self.cycle_foot_z = ref.foot_pos[start:stop, :, 2]  # (fpc, 2)
            self.cycle_contact = ref.contact[start:stop]  # (fpc, 2)
            self.fpc = stop - start
            self.imitated = ref.imitated_index
            self._init_qpos, self._init_qvel = self._reference_states(start, stop)
        else:  # per-environment cycles of the commands (rl.env.commands)
            lib = self.library
            self.box = CommandBox(lib, cfg.commands, zero_fraction=cfg.zero_command_fraction,
                                  library_reach=cfg.library_reach, sampling=cfg.command_sampling,
                                  focus=cfg.command_focus, edges=cfg.command_edges)
            self.fpc = lib.frames
            self.cycle_contact = lib.contact
            self.imitated = np.array([robot.joint_names.index(j) for j in lib.meta["imitated_joints"]])
            self.step_period_s, self.swing_height_m = lib.meta["gait"]["step_period"], lib.meta["gait"]["swing_height"]
            self.double_support = lib.meta["gait"]["double_support"]
            self.imitated_step_period_s = self.step_period_s
            n, fpc, nj = cfg.num_envs, self.fpc, robot.nj
            self.commands = np.zeros((n, 3))
            self._cycles = {"joint_pos": np.zeros((n, fpc, nj)), "joint_vel": np.zeros((n, fpc, nj)),
                            "foot_z": np.zeros((n, fpc, 2)), "base_z": np.zeros((n, fpc)),
                            "base_lin_vel": np.zeros((n, fpc, 3)), "base_ang_vel": np.zeros((n, fpc, 3))}
            self._cmd_steps = np.zeros(n, dtype=np.int64)
            self._resample_steps = max(1, int(round(cfg.command_resample_s / self.dt)))
            self._held = False
            #: Per environment, its command segment's sums of vx and wz errors and its scored steps (the focus's).
            self._segment_error, self._segment_steps = np.zeros((n, 2)), np.zeros(n, dtype=np.int64)
            self._settle_steps = int(round(SETTLE_S / self.dt))
            self._scratch = mujoco.MjData(self.model)
        self._all = np.arange(cfg.num_envs)
        self.q_nominal = robot.q_nominal
        #: The anchor's reference share s under the adaptive anchor (rl.env.anchor); the training loop moves it.
        self.anchor_share = float(cfg.anchor_share)
        lo, hi = self.model.actuator_ctrlrange[self.index.actuator].T
        self._ctrl_lo, self._ctrl_hi = lo, hi

        n, nj = self.num_envs, robot.nj
        self.phase0 = np.zeros(n, dtype=np.int64)
        self.ep_len = np.zeros(n, dtype=np.int64)  # control steps since the episode started
        self.ep_offset = np.zeros(n, dtype=np.int64)  # initial random episode length (counts toward time-outs)
        # frames the learned clock has run ahead of one frame per step since the episode started (0: reference clock)
        self.clock_lead = np.zeros(n)
        self.clock_rate = np.ones(n)  # the learned clock's rate during the last step [frames per control step]
        self.episode_length_buf = torch.zeros(n, dtype=torch.long)
        self.last_action = np.zeros((n, nj))
        self.action = np.zeros((n, nj))
        # the joint position targets [rad] the last step's action set (offset + scale * action, clipped to the
        # actuators' control ranges)
        self.last_targets = np.zeros((n, nj))
        self.qd_prev = np.zeros((n, nj))
        # the soles' floor positions and contacts at the last step's end (the feet_slip term's speeds)
        self._foot_xy_prev = np.zeros((n, 2, 2))
        self._foot_yaw_prev = np.zeros((n, 2))  # and their yaw angles [rad] (the feet_twist term's rates)
        self._contact_prev = np.zeros((n, 2), dtype=bool)
        # control steps each foot has been off the floor, and the shortest air phase that is a step (the hops term)
        self._air_steps = np.zeros((n, 2), dtype=np.int64)
        self._step_air_steps = step_air_samples(dt=self.dt, step_period_s=self.step_period_s,
                                                double_support=self.double_support)
        # (vx, vy, wz) of the base over each environment's last gait cycle (the *_cycle terms)
        self._cycle_velocity = CycleMean(n, self.fpc, 3)
        self.term_names = [f"{g}/{t}" for g in R.GROUPS for t in getattr(self.rewards, g)]
        self._sums = {k: np.zeros(n) for k in ("performance", "imitation", "omega", "vx", "vy", "wz", "reward",
                                                *self.term_names)}
        self.step_means = _empty_step_means()
        self.finished: list[dict[str, np.ndarray]] = []
        self.last_terms: dict[str, np.ndarray] = {}
        self.last_quantities: R.StepQuantities | None = None
        self.last_weight = np.zeros(n)
        sizes = actor_term_sizes(robot.nj)
        actor = tuple((t, sizes[t]) for t in self.actor_terms)
        self.layout = ObsLayout(actor=actor, critic=actor + tuple((t.name, t.size(self)) for t in PRIVILEGED_TERMS))
        self.reset_envs(np.arange(n))
        if cfg.random_initial_episode_length:  # legged_gym's init_at_random_ep_len: spread the time-outs
            self.ep_offset[:] = self.rng.integers(0, self.max_episode_length, size=n)
        self.episode_length_buf = torch.from_numpy(self.ep_len + self.ep_offset)
        self._obs, self._obs_stale = self._observe(), False

    # -- VecEnv contract -------------------------------------------------------------------
    def get_observations(self) -> TensorDict:
        """The observation of the current state (recomputed after a reset or a new command from outside
        :meth:`step`, so that an evaluation's first action never sees the previous rollout's last state)."""
        if self._obs_stale:
            self._obs, self._obs_stale = self._observe(), False
        return self._obs

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        a = actions.detach().cpu().numpy().astype(np.float64)
        if not np.all(np.isfinite(a)):
            e = int(np.flatnonzero(~np.isfinite(a).all(axis=1))[0])
            raise GaitrefError(f"the policy output NaN/inf actions (environment {e}): its observations or weights "
                               "are not finite")
        a = np.clip(a, -ACTION_CLIP, ACTION_CLIP)
        nj = self.robot.nj
        a, a_clock = a[:, :nj], a[:, nj:]
        self.action = a
        targets = np.clip(self.action_offset() + self.cfg.action_scale * a, self._ctrl_lo, self._ctrl_hi)
        self.last_targets = targets
        pushed = self.randomizer.pushes(self.dt)
        if pushed is not None:
            self.push(*pushed)
        diverged = self._advance(targets)
        if self.has_clock_action:  # the state at the step's end is compared with the phase the clock has reached
            self.clock_rate = next_clock_rate(self.cfg.clock, self.clock_rate, a_clock[:, 0], self.cfg.clock_rate_range,
                                              self.cfg.clock_gain_value, self.dt)
            self.clock_lead = self.clock_lead + self.clock_rate - 1.0
        s = self.quantities()
        terms = {f"{g}/{name}": v for g in R.GROUPS for name, v in R.group_terms(getattr(self.rewards, g), s).items()}
        groups = {g: sum((v for k, v in terms.items() if k.startswith(g + "/")), start=np.zeros(self.num_envs))
                  for g in R.GROUPS}
        r_i, r_p = groups["imitation"], groups["performance"]
        w_p = self.weighting.performance_weight(r_i, r_p, R.r_star(self.dt))
        reward = (1.0 - w_p) * r_i + w_p * r_p + groups["regularization"] + groups["other"]
        if diverged.any():
            reward[diverged] = self.rewards.other.get("fell", 0.0)
        self._check_finite(reward, terms, diverged)
        self.last_terms, self.last_weight, self.last_quantities = terms, w_p, s
        fell = (s.height < self.robot.spec.fall_height) | diverged
        self.ep_len += 1
        timeout = (self.ep_len + self.ep_offset >= self.max_episode_length) & ~fell
        self._accumulate(r_p, r_i, w_p, s, reward, terms)
        self.last_action = a
        self.qd_prev = self._qvel[:, self.index.dof].copy()
        self._foot_xy_prev, self._contact_prev = s.foot_xy, s.contact
        self._foot_yaw_prev = s.foot_yaw
        _, self._air_steps = hops_now(s.contact, self._air_steps, self._step_air_steps)
        self._cycle_velocity.push(_planar_velocity(s.v_base, s.w_base))
        done = fell | timeout
        if self.box is not None and not self._held:  # new commands for the environments whose time is up
            if self.box.focus is not None:
                self._add_to_segments(s)
            self._cmd_steps += 1
            due = (self._cmd_steps >= self._resample_steps) & ~done
            if self.box.focus is not None:  # a segment ends with a new command or with its episode
                ended = np.flatnonzero(due | done)
                if len(ended):
                    self._end_segments(ended, fell[ended])
            due = np.flatnonzero(due)
            if len(due):
                self.set_commands(due, self.box.sample(self.rng, len(due)))
        if done.any():
            ids = np.flatnonzero(done)
            self._finish(ids, fell[ids])
            self.reset_envs(ids)
        self.episode_length_buf = torch.from_numpy(self.ep_len + self.ep_offset)
        self._obs, self._obs_stale = self._observe(), False
        extras = {"time_outs": torch.from_numpy(timeout)}
        return (self._obs, torch.from_numpy(reward.astype(np.float32)), torch.from_numpy(done), extras)

    def _add_to_segments(self, s: R.StepQuantities) -> None:
        """Add this step to each environment's command segment, once the segment has settled."""
        scored = self._cmd_steps >= self._settle_steps
        err = np.stack([s.v_base[:, 0] - self.commands[:, 0], s.w_base[:, 2] - self.commands[:, 2]], axis=1)
        self._segment_error += err * scored[:, None]  # signed: the segment's mean velocity is scored, as the map's
        self._segment_steps += scored

    def _end_segments(self, ids: np.ndarray, fell: np.ndarray) -> None:
        """Score the command segments of environments ``ids`` (``fell``: ended by a fall) into the focus's cells;
        a segment that ended by a time-out before any scored step is left out."""
        keep = fell | (self._segment_steps[ids] > 0)
        k = ids[keep]
        self.box.focus.record(self.commands[k], segment_tracked(fell[keep], self._segment_error[k],
                                                                self._segment_steps[k]))
        self._segment_error[ids], self._segment_steps[ids] = 0.0, 0

    def reseed(self, seed: int) -> None:
        """Restart the random streams (initial phases, randomisation, noise, pushes) from ``seed``."""
        self.rng = self.randomizer.rng = np.random.default_rng(seed)

    def push(self, ids: np.ndarray, dv_world_xy: np.ndarray) -> None:
        """Push environments ``ids``: change their base's horizontal velocity by ``dv_world_xy`` [m/s],
        world frame (an impulse of total mass x dv at the base; all links move with the base)."""
        self._qvel[ids, 0:2] += dv_world_xy

    # -- internals -------------------------------------------------------------------------
    def _advance(self, targets: np.ndarray) -> np.ndarray:
        """Hold ``targets`` for one control period (each environment's latency delays them by whole
        physics steps); return which simulations MuJoCo reported as diverged."""
        diverged = np.zeros(self.num_envs, dtype=bool)
        lag, n_sub, act = self.randomizer.latency_steps, self.physics.substeps, self.index.actuator
        hist = self._target_history
        hist[1:] = hist[:-1]
        hist[0] = targets
        chunks = [(n_sub, None)] if not lag.any() else [(1, s) for s in range(n_sub)]
        for nstep, s in chunks:
            if s is None:
                self._ctrl[:, act] = targets
            else:  # the target issued ceil((lag - s) / n_sub) control steps ago is the one in force
                back = np.minimum(np.maximum(0, -((s - lag) // n_sub)), len(hist) - 1)
                self._ctrl[:, act] = hist[back, np.arange(self.num_envs)]
            try:
                self.batch.step(nstep=nstep)
            except mjbatch.SimulationError as e:  # diverged simulations: they count as falls
                diverged[np.asarray(e.ids, dtype=int)] = True
        return diverged

    def _check_finite(self, reward: np.ndarray, terms: dict[str, np.ndarray], diverged: np.ndarray) -> None:
        bad = ~np.isfinite(reward) & ~diverged
        if not bad.any():
            return
        e = int(np.flatnonzero(bad)[0])
        state_ok = bool(np.all(np.isfinite(self._qpos[e])) and np.all(np.isfinite(self._qvel[e])))
        names = [k for k, v in terms.items() if not np.isfinite(v[e])] or ["the AdaMimic weight w^P"]
        raise RewardError(f"reward term {', '.join(names)} is not finite in environment {e} "
                          f"({'from a finite state' if state_ok else 'from a non-finite state MuJoCo did not flag'})")

    def _reference_states(self, start: int, stop: int) -> tuple[np.ndarray, np.ndarray]:
        """Full qpos/qvel for every frame of the steady cycle, heading 0, feet on the floor."""
        m, ref = self.model, self.ref
        d = mujoco.MjData(m)
        qpos, qvel = [], []
        base_yaw = ref.base_yaw
        for k in range(start, stop):
            c, s = np.cos(-base_yaw[k]), np.sin(-base_yaw[k])
            Rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
            set_state(m, d, self.index, np.array([0.0, 0.0, ref.base_pos[k, 2]]), np.array([0, 0, 0, 1.0]),
                      ref.joint_pos[k], Rz @ ref.base_lin_vel[k], Rz @ ref.base_ang_vel[k], ref.joint_vel[k])
            place_on_floor(m, d, self.index)
            qpos.append(d.qpos.copy())
            qvel.append(d.qvel.copy())
        return np.array(qpos), np.array(qvel)

    def reference_along_command(self, ids: np.ndarray) -> np.ndarray:
        """``(len(ids),)`` the planar velocity of each environment's reference over its cycle (heading frame)
        dotted with its command [m^2/s^2]: positive where the reference moves along the command, negative where
        it moves against it (:func:`gaitref.simulation.timing.start_rates`)."""
        ids = np.asarray(ids)
        if self.box is None:
            v_xy = np.broadcast_to(self._init_qvel[:, :2].mean(axis=0), (len(ids), 2))
        else:
            v_xy = self._cycles["base_lin_vel"][ids, :, :2].mean(axis=1)
        return np.sum(v_xy * self.env_commands()[ids, :2], axis=1)

    def env_commands(self) -> np.ndarray:
        """``(N, 3)`` command of each environment (vx [m/s], vy [m/s], wz [rad/s])."""
        if self.box is None:
            return np.broadcast_to(self.command, (self.num_envs, 3))
        return self.commands

    def set_commands(self, ids: np.ndarray, commands: np.ndarray) -> None:
        """Give environments ``ids`` the ``(len(ids), 3)`` commands and their library cycles (command box only)."""
        if self.box is None:
            raise GaitrefError("set_commands needs a command box (a gait library)")
        ids = np.asarray(ids)
        self.commands[ids] = commands
        cyc = self.box.cycles(self.commands[ids])
        for name, arr in self._cycles.items():
            arr[ids] = getattr(cyc, name)
        self._cmd_steps[ids] = 0

    def hold_commands(self, command: np.ndarray | None) -> None:
        """Hold every environment at ``command`` ((3,) or (N, 3)) from now on, through resets (evaluations);
        ``None`` resumes sampling. With one reference, ``command`` (3,) replaces the target."""
        if self.box is None:
            if command is not None:
                self.command = np.asarray(command, dtype=float).reshape(3)
                self._obs_stale = True
            return
        self._held = command is not None
        if command is not None:
            c = np.broadcast_to(np.asarray(command, dtype=float), (self.num_envs, 3))
            self.set_commands(self._all, c)
            self.command = c[0].copy()
            self._obs_stale = True  # the observation shows the new command at once

    def ref_q(self, frames: np.ndarray) -> np.ndarray:
        """``(N, nj)`` reference joint positions of each environment at its cycle frame ``frames`` (N,; whole
        frames, or fractional ones under the learned clock, interpolated:
        :func:`gaitref.simulation.timing.at_phase`)."""
        if self.box is None:
            return at_phase(self.cycle_q, frames)
        return at_phase_each(self._cycles["joint_pos"], frames)

    def _box_states(self, ids: np.ndarray, j: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """qpos/qvel of environments ``ids`` at frames ``j`` of their own cycles, heading 0, feet on the floor."""
        m, d, c = self.model, self._scratch, self._cycles
        qpos, qvel = np.empty((len(ids), m.nq)), np.empty((len(ids), m.nv))
        for k, (e, f) in enumerate(zip(ids, j, strict=True)):
            set_state(m, d, self.index, np.array([0.0, 0.0, c["base_z"][e, f]]), np.array([0, 0, 0, 1.0]),
                      c["joint_pos"][e, f], c["base_lin_vel"][e, f], c["base_ang_vel"][e, f], c["joint_vel"][e, f])
            place_on_floor(m, d, self.index)
            qpos[k], qvel[k] = d.qpos, d.qvel
        return qpos, qvel

    def reset_envs(self, ids: np.ndarray, phases: np.ndarray | None = None, rates: np.ndarray | None = None) -> None:
        """Reference state initialisation at random phases of the steady cycle (or at ``phases``); with a
        command box, a new command first (unless commands are held). Under the steered clock, at ``rates`` (or,
        with ``clock_random_start``, rates drawn from ``clock_rate_range``; else :attr:`clock_start_rate`)."""
        j = self.rng.integers(0, self.fpc, size=len(ids)) if phases is None else np.asarray(phases) % self.fpc
        self.randomizer.resample(ids)
        if self.box is None:
            self._qpos[ids] = self._init_qpos[j]
            self._qvel[ids] = self._init_qvel[j]
            q_ref = self.cycle_q[j]
            qd0 = self._init_qvel[j][:, self.index.dof]
        else:
            if not self._held:
                self.set_commands(ids, self.box.sample(self.rng, len(ids)))
            qpos, qvel = self._box_states(np.asarray(ids), j)
            self._qpos[ids], self._qvel[ids] = qpos, qvel
            q_ref = self._cycles["joint_pos"][ids, j]
            qd0 = qvel[:, self.index.dof]
        self._ctrl[np.ix_(ids, self.index.actuator)] = q_ref
        self._target_history[:, ids] = q_ref
        self.phase0[ids] = j
        self.ep_len[ids] = 0
        self.ep_offset[ids] = 0
        self.clock_lead[ids] = 0.0
        if self.steered_clock:  # the reference played at the start rate: its velocities scale with the rate
            lo, hi = self.cfg.clock_rate_range
            if rates is not None:
                rate = np.broadcast_to(np.asarray(rates, dtype=float), (len(ids),)).copy()
            elif self.cfg.clock_random_start:
                along = self.reference_along_command(ids) if self.cfg.clock_starts == "toward" else None
                rate = start_rates(self.rng, len(ids), (lo, hi), along)
            else:
                rate = np.full(len(ids), self.clock_start_rate)
            self.clock_rate[ids] = rate
            self._qvel[ids] *= rate[:, None]
            qd0 = qd0 * rate[:, None]
        a = (q_ref - self.action_offset()[ids]) / self.cfg.action_scale
        self.last_action[ids] = a
        self.action[ids] = a
        self.qd_prev[ids] = qd0
        self._contact_prev[ids] = False  # a new episode's first step has no slip to measure
        self._air_steps[ids] = 0
        self._cycle_velocity.clear(ids)
        for v in self._sums.values():
            v[ids] = 0.0
        self._obs_stale = True

    def perturb_joints(self, ids: np.ndarray, dq_rad: np.ndarray, dqd_radps: np.ndarray) -> None:
        """Add ``(len(ids), nj)`` offsets to the joint positions [rad] and velocities [rad/s] of environments
        ``ids`` (an evaluation's start states; the observation follows)."""
        self._qpos[np.ix_(ids, self.index.qpos)] += dq_rad
        self._qvel[np.ix_(ids, self.index.dof)] += dqd_radps
        self._obs_stale = True

    def hold_still(self, ids: np.ndarray) -> None:
        """Stop environments ``ids``: every joint and base velocity zero (a start from standing still)."""
        self._qvel[ids] = 0.0
        self.qd_prev[ids] = 0.0
        self._obs_stale = True

    def action_offset(self) -> np.ndarray:
        """``(N, nj)`` joint targets of a zero action [rad]: the nominal posture, the reference frame held during
        this step (:func:`gaitref.simulation.timing.target_frame`), or (adaptive) the nominal posture plus
        :attr:`anchor_share` of the way to that frame."""
        q_ref = self.ref_q(self._phase_at(target_frame(self.phase0 + self.ep_len)))
        return zero_action_targets(self.cfg.action_offset, self.q_nominal, q_ref, self.anchor_share)

    def phase(self) -> np.ndarray:
        """Each environment's reference phase in frames of the steady cycle, in [0, fpc): whole frames (int) under
        the reference's clock, fractional (float) under the learned clock. Open loop (the reference clock),
        control step ``k`` holds frame ``k``'s target and its end state is compared with frame ``k + 1``
        (:mod:`gaitref.simulation.timing`): :meth:`step` compares the state with the phase the step ends on."""
        return self._phase_at(self.phase0 + self.ep_len)

    def _phase_at(self, whole: np.ndarray) -> np.ndarray:
        """The phase after ``whole`` control steps of one frame each, with the learned clock's lead."""
        if not self.has_clock_action:
            return whole % self.fpc
        return np.mod(whole + self.clock_lead, self.fpc)

    def phase_index(self) -> np.ndarray:
        """Reference frame (within the steady cycle) of each environment's current state (the phase's whole frame)."""
        return np.floor(self.phase()).astype(np.int64) % self.fpc

    def foot_contacts(self) -> np.ndarray:
        """``(N, 2)`` feet on the floor (left, right): touch force above 5 % of the robot's weight."""
        return self.index.foot_forces(self._sensordata) > self.index.contact_force_threshold

    def foot_heights(self) -> np.ndarray:
        """``(N, 2)`` sole heights above the floor [m]."""
        return self._site_xpos[:, self.index.sole_site, 2]

    def foot_yaws(self) -> np.ndarray:
        """``(N, 2)`` the soles' yaw angles about the world vertical [rad] (the sole frame's x axis on the floor)."""
        xmat = self._site_xmat[:, self.index.sole_site]  # (N, 2, 9), row-major rotation matrices
        return np.arctan2(xmat[..., 3], xmat[..., 0])

    def quantities(self) -> R.StepQuantities:
        """What the reward terms read after a step (the state at the step's end, before resets)."""
        qpos, qvel, idx = self._qpos, self._qvel, self.index
        quat = qpos[:, 3:7]
        q = qpos[:, idx.qpos]
        qd = qvel[:, idx.dof]
        # the phase this step ends on (``step`` counts the step after the terms): one frame on, or the clock's rate
        ref_phase = self._phase_at(compared_frame(self.phase0 + self.ep_len))
        ref_idx = np.rint(ref_phase).astype(np.int64) % self.fpc  # the nearest frame (the contact pattern's)
        foot_z_ref = (at_phase(self.cycle_foot_z, ref_phase) if self.box is None
                      else at_phase_each(self._cycles["foot_z"], ref_phase))
        contact = self.foot_contacts()
        foot_xy = self._site_xpos[:, idx.sole_site, :2].copy()
        held = contact & self._contact_prev  # on the floor at both ends of the step
        slip = np.where(held, np.linalg.norm(foot_xy - self._foot_xy_prev, axis=-1) / self.dt, 0.0)
        foot_yaw = self.foot_yaws()
        turned = np.angle(np.exp(1j * (foot_yaw - self._foot_yaw_prev)))  # wrapped to (-pi, pi]
        twist = np.where(held, np.abs(turned) / self.dt, 0.0)
        hop, _ = hops_now(contact, self._air_steps, self._step_air_steps)
        v_base, w_base = quat_rotate_inverse(quat, qvel[:, :3]), qvel[:, 3:6]
        return R.StepQuantities(
            dt=self.dt, q=q[:, self.imitated], q_ref=self.ref_q(ref_phase)[:, self.imitated],
            v_base=v_base, w_base=w_base,
            velocity_cycle_mean=self._cycle_velocity.mean_with(_planar_velocity(v_base, w_base)),
            command=self.command if self.box is None else self.commands,
            torque=self._force[:, idx.actuator], qdd=(qd - self.qd_prev) / self.dt, action=self.action,
            last_action=self.last_action, height=qpos[:, 2].copy(), fall_height=self.robot.spec.fall_height,
            qd=qd, foot_z=self.foot_heights(), foot_z_ref=foot_z_ref,
            contact=contact, contact_ref=self.cycle_contact[ref_idx], foot_xy=foot_xy, foot_slip=slip,
            foot_yaw=foot_yaw, foot_twist=twist, hops=hop, legs_touching=idx.legs_touching(self._sensordata),
            servo_load=self.robot.motor_torque(self._force[:, idx.actuator], qd) / self.robot.continuous_torque,
        )

    def _accumulate(self, r_p: np.ndarray, r_i: np.ndarray, w_p: np.ndarray, s: R.StepQuantities,
                    reward: np.ndarray, terms: dict[str, np.ndarray]) -> None:
        m = self.step_means  # per-step means over environments, normalised by R* as in the paper's Fig. 8
        m["performance"] += float(r_p.mean()) / R.r_star(self.dt)
        m["imitation"] += float(r_i.mean()) / R.r_star(self.dt)
        m["omega"] += float(w_p.mean())
        m["encouraged"] += float((w_p < 1.0).mean())  # Eq. 6 pays for imitation (1 - w^P > 0)
        m["discouraged"] += float((w_p > 1.0).mean())  # ... or against it
        m["vx"] += float(s.v_base[:, 0].mean())
        m["vy"] += float(s.v_base[:, 1].mean())
        m["wz"] += float(s.w_base[:, 2].mean())
        m["clock_rate"] += float(self.clock_rate.mean())
        m["steps"] += 1
        sums = self._sums
        sums["performance"] += r_p
        sums["imitation"] += r_i
        sums["omega"] += w_p
        sums["vx"] += s.v_base[:, 0]
        sums["vy"] += s.v_base[:, 1]
        sums["wz"] += s.w_base[:, 2]
        sums["reward"] += reward
        for k, v in terms.items():
            sums[k] += v

    def _finish(self, ids: np.ndarray, fell: np.ndarray) -> None:
        n = self.ep_len[ids].astype(float)
        max_s = self.cfg.episode_s
        self.finished.append({
            "performance": self._sums["performance"][ids] / max_s,
            "imitation": self._sums["imitation"][ids] / max_s,
            "omega": self._sums["omega"][ids] / n,
            "episode_length_s": n * self.dt,
            "vx": self._sums["vx"][ids] / n, "vy": self._sums["vy"][ids] / n, "wz": self._sums["wz"][ids] / n,
            "return": self._sums["reward"][ids],
            "fell": fell.astype(float),
            **{f"term/{k}": self._sums[k][ids] for k in self.term_names},
        })

    def pop_step_means(self) -> dict[str, float]:
        """Mean r^P / R*, r^I / R*, w^P, the shares of steps with w^P < 1 (encouraged) and > 1 (discouraged),
        base-frame vx [m/s], vy [m/s], wz [rad/s] and the phase rate (1: the reference's clock) over the steps (and
        environments) since the last call."""
        m = self.step_means
        n = max(m["steps"], 1)
        out = {k: v / n for k, v in m.items() if k != "steps"}
        self.step_means = _empty_step_means()
        return out

    def pop_finished(self) -> dict[str, np.ndarray]:
        """Statistics of the episodes finished since the last call, concatenated."""
        if not self.finished:
            return {}
        out = {k: np.concatenate([f[k] for f in self.finished]) for k in self.finished[0]}
        self.finished = []
        return out

    def _observe(self) -> TensorDict:
        blocks = actor_observation(
            self.actor_terms, base_quat_wxyz=self._qpos[:, 3:7], base_ang_vel=self._qvel[:, 3:6],
            command=self.env_commands(), joint_pos=self._qpos[:, self.index.qpos],
            joint_vel=self._qvel[:, self.index.dof], q_nominal=self.q_nominal, last_action=self.last_action,
            frame=self.phase(), cycle_frames=self.fpc, clock_rate=self.clock_rate)
        privileged = [t.fn(self) for t in PRIVILEGED_TERMS]
        critic = np.concatenate([*blocks, *privileged], axis=1)  # the critic sees the clean values
        noisy = []
        for t, b in zip(self.actor_terms, blocks, strict=True):
            noise = self.randomizer.observation_noise(t, b.shape)
            noisy.append(b if noise is None else b + noise)
        actor = np.concatenate(noisy, axis=1)
        return TensorDict({"policy": torch.from_numpy(actor.astype(np.float32)),
                           "critic": torch.from_numpy(critic.astype(np.float32))}, batch_size=[self.num_envs])
