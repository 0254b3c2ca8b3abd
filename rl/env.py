"""The AdaMimic training environment: N MuJoCo simulations stepped by ``mujoco.batch.Batch``.

Implements rsl-rl-lib 5.x's ``VecEnv``. Same scene and control as ``gaitref check``: the policy
outputs joint targets at 50 Hz (``q_nominal + action_scale * action``), PD at 200 Hz (4
substeps) within the servo torque limits. The reference plays cyclically by phase: its steady
cycle is looped, and each episode starts at a random phase in the reference's state (reference
state initialisation). An episode ends when the base drops below the fall height (alive reward
-50, reported as a failure) or after ``episode_s`` (reported as a time-out).

Observation layout (actor, group ``policy``), in order:
``base_ang_vel`` (3, base frame, rad/s), ``projected_gravity`` (3), ``command`` (3),
``joint_pos`` (nj, relative to the nominal posture, rad), ``joint_vel`` (nj, rad/s),
``last_action`` (nj), ``phase`` (2: sin, cos). The critic (group ``critic``) sees the same plus
``base_lin_vel`` (3, base frame, m/s), ``base_height`` (1, m) and ``reference_joint_pos``
(imitated joints, rad).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import mujoco
import numpy as np
import torch
from mujoco import batch as mjbatch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from gaitref.errors import GaitrefError
from gaitref.reference import Reference
from gaitref.robot import Robot
from gaitref.scene import PhysicsConfig, SceneIndex, build_model, place_on_floor, set_state
from rl import rewards as R
from rl.config import EnvConfig
from rl.weights import parse_weighting

ACTION_CLIP = 100.0  # legged_gym's clip_actions


def quat_rotate_inverse(q_wxyz: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate world vectors ``v`` (N, 3) into the frames of unit quaternions ``q_wxyz`` (N, 4)."""
    w = q_wxyz[:, :1]
    u = q_wxyz[:, 1:]
    t = 2.0 * np.cross(u, v)
    return v - w * t + np.cross(u, t)


@dataclass(frozen=True)
class ObsLayout:
    """Names and sizes of the observation blocks, in order."""

    actor: tuple[tuple[str, int], ...]
    critic: tuple[tuple[str, int], ...]

    def size(self, group: str) -> int:
        return sum(n for _, n in getattr(self, group))


class MimicEnv(VecEnv):
    """AdaMimic walking environment on a reference (see the module docstring)."""

    def __init__(self, robot: Robot, ref: Reference, cfg: EnvConfig, *, seed: int = 0,
                 physics: PhysicsConfig | None = None, device: str = "cpu") -> None:
        if tuple(ref.joint_names) != robot.joint_names:
            raise GaitrefError("reference joint names do not match the robot")
        physics = physics or PhysicsConfig()
        physics = replace(physics, solver_iterations=cfg.solver_iterations,
                          ls_iterations=min(physics.ls_iterations, max(cfg.solver_iterations, 4)))
        if abs(physics.control_dt - ref.dt) > 1e-9:
            raise GaitrefError(f"reference dt {ref.dt} s differs from the control period {physics.control_dt} s")
        self.robot, self.ref, self.cfg, self.physics = robot, ref, cfg, physics
        self.device = device
        self.num_envs = cfg.num_envs
        self.num_actions = robot.nj
        self.dt = physics.control_dt
        self.max_episode_length = int(round(cfg.episode_s / self.dt))
        self.episode_length_buf = torch.zeros(self.num_envs, dtype=torch.long)
        self.weighting = parse_weighting(cfg.weighting)
        self.command = np.asarray(cfg.target, dtype=float)
        self.rng = np.random.default_rng(seed)

        self.model = build_model(robot, physics)
        self.index = SceneIndex(self.model, robot)
        self.batch = mjbatch.Batch(self.model, nsim=self.num_envs, nthread=cfg.threads)
        self._qpos, self._qvel = self.batch.bind("qpos"), self.batch.bind("qvel")
        self._ctrl, self._force = self.batch.bind("ctrl"), self.batch.bind("actuator_force")

        start, stop = ref.meta["steady_cycle"]
        self.cycle_q = ref.joint_pos[start:stop]  # (fpc, nj)
        self.fpc = stop - start
        self.imitated = ref.imitated_index
        self._init_qpos, self._init_qvel = self._reference_states(start, stop)
        self.q_nominal = robot.q_nominal
        lo, hi = self.model.actuator_ctrlrange[self.index.actuator].T
        self._ctrl_lo, self._ctrl_hi = lo, hi

        n, nj = self.num_envs, robot.nj
        self.phase0 = np.zeros(n, dtype=np.int64)
        self.ep_len = np.zeros(n, dtype=np.int64)
        self.last_action = np.zeros((n, nj))
        self.action = np.zeros((n, nj))
        self.qd_prev = np.zeros((n, nj))
        self._sums = {k: np.zeros(n) for k in ("performance", "imitation", "omega", "vx", "vy", "wz", "reward")}
        self.step_means = {"performance": 0.0, "imitation": 0.0, "omega": 0.0, "steps": 0}
        self.finished: list[dict[str, np.ndarray]] = []
        self.layout = ObsLayout(
            actor=(("base_ang_vel", 3), ("projected_gravity", 3), ("command", 3), ("joint_pos", nj),
                   ("joint_vel", nj), ("last_action", nj), ("phase", 2)),
            critic=(("base_ang_vel", 3), ("projected_gravity", 3), ("command", 3), ("joint_pos", nj),
                    ("joint_vel", nj), ("last_action", nj), ("phase", 2), ("base_lin_vel", 3), ("base_height", 1),
                    ("reference_joint_pos", len(self.imitated))),
        )
        self.reset_envs(np.arange(n))
        self._obs = self._observe()

    # -- VecEnv contract -------------------------------------------------------------------
    def get_observations(self) -> TensorDict:
        return self._obs

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        a = np.clip(actions.detach().cpu().numpy().astype(np.float64), -ACTION_CLIP, ACTION_CLIP)
        self.action = a
        targets = np.clip(self.q_nominal + self.cfg.action_scale * a, self._ctrl_lo, self._ctrl_hi)
        self._ctrl[:, self.index.actuator] = targets
        failed = np.zeros(self.num_envs, dtype=bool)
        try:
            self.batch.step(nstep=self.physics.substeps)
        except mjbatch.SimulationError as e:  # diverged simulations count as falls
            failed[np.asarray(e.ids, dtype=int)] = True
        s = self._quantities()
        r_i = R.group_sum(R.IMITATION, s)
        r_p = R.group_sum(R.PERFORMANCE, s)
        w_p = self.weighting.performance_weight(r_i, r_p, R.r_star(self.dt))
        reward = (1.0 - w_p) * r_i + w_p * r_p + R.group_sum(R.REGULARIZATION, s) + R.group_sum(R.OTHER, s)
        fell = (s.height < self.robot.spec.fall_height) | failed | ~np.isfinite(reward)
        reward = np.where(failed | ~np.isfinite(reward), -50.0, reward)
        self.ep_len += 1
        timeout = (self.ep_len >= self.max_episode_length) & ~fell
        self._accumulate(r_p, r_i, w_p, s, reward)
        self.last_action = a
        self.qd_prev = self._qvel[:, self.index.dof].copy()
        done = fell | timeout
        if done.any():
            ids = np.flatnonzero(done)
            self._finish(ids, fell[ids])
            self.reset_envs(ids)
        self.episode_length_buf = torch.from_numpy(self.ep_len.copy())
        self._obs = self._observe()
        extras = {"time_outs": torch.from_numpy(timeout)}
        return (self._obs, torch.from_numpy(reward.astype(np.float32)), torch.from_numpy(done), extras)

    # -- internals -------------------------------------------------------------------------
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

    def reset_envs(self, ids: np.ndarray) -> None:
        """Reference state initialisation at a random phase of the steady cycle."""
        j = self.rng.integers(0, self.fpc, size=len(ids))
        self._qpos[ids] = self._init_qpos[j]
        self._qvel[ids] = self._init_qvel[j]
        q_ref = self.cycle_q[j]
        self._ctrl[np.ix_(ids, self.index.actuator)] = q_ref
        self.phase0[ids] = j
        self.ep_len[ids] = 0
        a = (q_ref - self.q_nominal) / self.cfg.action_scale
        self.last_action[ids] = a
        self.action[ids] = a
        self.qd_prev[ids] = self._init_qvel[j][:, self.index.dof]
        for v in self._sums.values():
            v[ids] = 0.0

    def _phase_index(self) -> np.ndarray:
        return (self.phase0 + self.ep_len) % self.fpc

    def _quantities(self) -> R.StepQuantities:
        qpos, qvel, idx = self._qpos, self._qvel, self.index
        quat = qpos[:, 3:7]
        q = qpos[:, idx.qpos]
        qd = qvel[:, idx.dof]
        ref_idx = (self.phase0 + self.ep_len + 1) % self.fpc  # the frame this step ends on
        return R.StepQuantities(
            dt=self.dt, q=q[:, self.imitated], q_ref=self.cycle_q[ref_idx][:, self.imitated],
            v_base=quat_rotate_inverse(quat, qvel[:, :3]), w_base=qvel[:, 3:6], command=self.command,
            torque=self._force[:, idx.actuator], qdd=(qd - self.qd_prev) / self.dt, action=self.action,
            last_action=self.last_action, height=qpos[:, 2].copy(), fall_height=self.robot.spec.fall_height,
        )

    def _accumulate(self, r_p: np.ndarray, r_i: np.ndarray, w_p: np.ndarray, s: R.StepQuantities,
                    reward: np.ndarray) -> None:
        m = self.step_means  # per-step means over environments, normalised by R* as in the paper's Fig. 8
        m["performance"] += float(r_p.mean()) / R.r_star(self.dt)
        m["imitation"] += float(r_i.mean()) / R.r_star(self.dt)
        m["omega"] += float(w_p.mean())
        m["steps"] += 1
        sums = self._sums
        sums["performance"] += r_p
        sums["imitation"] += r_i
        sums["omega"] += w_p
        sums["vx"] += s.v_base[:, 0]
        sums["vy"] += s.v_base[:, 1]
        sums["wz"] += s.w_base[:, 2]
        sums["reward"] += reward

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
        })

    def pop_step_means(self) -> dict[str, float]:
        """Mean r^P / R*, r^I / R* and w^P over the steps since the last call."""
        m = self.step_means
        n = max(m["steps"], 1)
        out = {k: m[k] / n for k in ("performance", "imitation", "omega")}
        self.step_means = {"performance": 0.0, "imitation": 0.0, "omega": 0.0, "steps": 0}
        return out

    def pop_finished(self) -> dict[str, np.ndarray]:
        """Statistics of the episodes finished since the last call, concatenated."""
        if not self.finished:
            return {}
        out = {k: np.concatenate([f[k] for f in self.finished]) for k in self.finished[0]}
        self.finished = []
        return out

    def _observe(self) -> TensorDict:
        qpos, qvel, idx = self._qpos, self._qvel, self.index
        quat = qpos[:, 3:7]
        n = self.num_envs
        gravity = quat_rotate_inverse(quat, np.tile([0.0, 0.0, -1.0], (n, 1)))
        phase = 2 * np.pi * self._phase_index() / self.fpc
        actor = np.concatenate([
            qvel[:, 3:6], gravity, np.tile(self.command, (n, 1)), qpos[:, idx.qpos] - self.q_nominal,
            qvel[:, idx.dof], self.last_action, np.sin(phase)[:, None], np.cos(phase)[:, None],
        ], axis=1)
        critic = np.concatenate([
            actor, quat_rotate_inverse(quat, qvel[:, :3]), qpos[:, 2:3],
            self.cycle_q[self._phase_index()][:, self.imitated],
        ], axis=1)
        return TensorDict({"policy": torch.from_numpy(actor.astype(np.float32)),
                           "critic": torch.from_numpy(critic.astype(np.float32))}, batch_size=[n])
