"""Left/right mirror of observations and actions, for rsl-rl-lib's symmetry augmentation.

A biped's sagittal mirror (y -> -y) maps a state to another valid state: left and right joints swap,
and a joint's angle keeps or flips its sign depending on its axis (an angular velocity is a
pseudo-vector: (wx, wy, wz) mirrors to (-wx, wy, -wz)). The signs come from the kinematics (each
joint's axis at the nominal posture), not from names; only the left/right pairing uses the names.
The reference's phase moves by half a cycle (its steady cycle mirrors onto itself shifted by one
step), so (sin, cos) of the phase flip, and a residual action around the reference mirrors like a
joint target. :func:`mirror_batch` is the ``data_augmentation_func`` of rsl-rl's ``Symmetry``.
"""

from __future__ import annotations

import re
from typing import Any

import numpy as np
import torch
from tensordict import TensorDict

from gaitref.errors import GaitrefError

_PAIRS = (("left", "right"), ("Left", "Right"), ("LEFT", "RIGHT"), ("l_", "r_"), ("L", "R"))


def _partner(name: str, names: set[str]) -> str:
    for a, b in _PAIRS:
        for x, y in ((a, b), (b, a)):
            if x in name:
                candidate = name.replace(x, y)
                if candidate in names:
                    return candidate
    if re.search(r"left|right", name, re.IGNORECASE):
        raise GaitrefError(f"joint {name!r} has no mirror partner among the robot's joints")
    return name  # a joint on the sagittal plane (waist, head)


def joint_mirror(robot: Any) -> tuple[np.ndarray, np.ndarray]:
    """``(perm, sign)``: the mirror of joint vector q is ``sign * q[perm]``."""
    import pinocchio as pin

    names = list(robot.joint_names)
    q = robot.standing_configuration()
    pin.computeJointJacobians(robot.model, robot.data, q)
    axes = []
    for n in names:
        jid = robot.model.getJointId(n)
        J = pin.getJointJacobian(robot.model, robot.data, jid, pin.ReferenceFrame.WORLD)
        a = J[3:, robot.model.joints[jid].idx_v]
        axes.append(a / np.linalg.norm(a))
    axes = np.array(axes)
    perm = np.array([names.index(_partner(n, set(names))) for n in names])
    mirrored_axes = axes * np.array([-1.0, 1.0, -1.0])  # a pseudo-vector under y -> -y
    sign = np.einsum("ij,ij->i", axes, mirrored_axes[perm])
    if np.any(np.abs(np.abs(sign) - 1.0) > 0.1):
        bad = [names[i] for i in np.flatnonzero(np.abs(np.abs(sign) - 1.0) > 0.1)]
        raise GaitrefError(f"the robot is not left/right symmetric at these joints: {bad}")
    return perm, np.sign(sign)


class Mirror:
    """Column permutations and signs of the mirror, for each observation group and for the actions."""

    def __init__(self, env: Any) -> None:
        perm, sign = joint_mirror(env.robot)
        extra = np.arange(len(perm), env.num_actions)  # the learned clock's rate: the same on either side
        self.action_perm = np.concatenate([perm, extra])
        self.action_sign = np.concatenate([sign, np.ones(len(extra))])
        imitated = list(env.imitated)
        pos = {j: k for k, j in enumerate(imitated)}
        try:
            im_perm = np.array([pos[perm[j]] for j in imitated])
        except KeyError:
            raise GaitrefError("the imitated joints are not closed under the mirror") from None
        im_sign = sign[imitated]
        blocks = {
            "base_ang_vel": (np.arange(3), np.array([-1.0, 1.0, -1.0])),
            "projected_gravity": (np.arange(3), np.array([1.0, -1.0, 1.0])),
            "command": (np.arange(3), np.array([1.0, -1.0, -1.0])),
            "joint_pos": (perm, sign), "joint_vel": (perm, sign), "last_action": (perm, sign),
            "phase": (np.arange(2), np.array([-1.0, -1.0])),  # half a cycle later
            "clock_rate": (np.arange(1), np.ones(1)),  # the steered clock's rate: the same on either side
            "base_lin_vel": (np.arange(3), np.array([1.0, -1.0, 1.0])),
            "base_height": (np.arange(1), np.ones(1)),
            "reference_joint_pos": (im_perm, im_sign),
        }
        self.groups = {}
        for group, layout in (("policy", env.layout.actor), ("critic", env.layout.critic)):
            cols, signs, start = [], [], 0
            for name, size in layout:
                if name not in blocks:
                    raise GaitrefError(f"no mirror for observation term {name!r}")
                p, s = blocks[name]
                if len(p) != size:
                    raise GaitrefError(f"observation term {name!r} has {size} columns, its mirror {len(p)}")
                cols.append(start + p)
                signs.append(s)
                start += size
            self.groups[group] = (torch.from_numpy(np.concatenate(cols)),
                                  torch.from_numpy(np.concatenate(signs).astype(np.float32)))

    def observations(self, obs: TensorDict) -> TensorDict:
        out = {}
        for key in obs.keys():
            cols, signs = self.groups[key]
            x = obs[key]
            out[key] = x[:, cols] * signs.to(x.dtype)
        return TensorDict(out, batch_size=obs.batch_size)

    def actions(self, a: torch.Tensor) -> torch.Tensor:
        return a[:, torch.from_numpy(self.action_perm)] * torch.from_numpy(self.action_sign).to(a.dtype)


def mirror_batch(env: Any, obs: TensorDict | None = None, actions: torch.Tensor | None = None
                 ) -> tuple[TensorDict | None, torch.Tensor | None]:
    """rsl-rl's augmentation: the batch, then its mirror, concatenated along the batch."""
    mirror = getattr(env, "_mirror", None)
    if mirror is None:
        mirror = env._mirror = Mirror(env)
    obs_out = torch.cat([obs, mirror.observations(obs)], dim=0) if obs is not None else None
    act_out = torch.cat([actions, mirror.actions(actions)], dim=0) if actions is not None else None
    return obs_out, act_out


def mirror_gap(policy: Any, mirror: Mirror, obs: TensorDict) -> np.ndarray:
    """``(A,)``: per action, the mean over the batch ``obs`` of (policy(mirrored obs) - mirror of policy(obs))^2,
    the policy's departure from the left/right mirror (rsl-rl's mirror loss is its mean over the actions); 0 for
    a mirror-symmetric policy. ``policy``: observations -> mean actions, e.g. an evaluation actor."""
    with torch.no_grad():
        a = policy(obs)
        a_m = policy(mirror.observations(obs))
    return torch.mean((a_m - mirror.actions(a)) ** 2, dim=0).double().numpy()
