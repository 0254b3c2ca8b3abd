"""``policy.json``, the contract between training and every player of a policy, and the observation it
describes.

Training writes it beside ``policy.onnx`` (:func:`rl.runs.export.policy_metadata`); ``gaitref play``, a
robot's loop (``examples/deploy_loop.py``) and the training environment itself build the actor's
observation with :func:`actor_observation`, so the three cannot drift apart. Fields: ``docs/robustness.md``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from gaitref.errors import PlayerError
from gaitref.rotations import quat_rotate_inverse
from gaitref.simulation.scene import PhysicsConfig
from gaitref.simulation.timing import CLOCK_GAIN, CLOCKS
from gaitref.validate import is_number

#: Training's physics for a policy.json written before it recorded ``training_physics``.
LEGACY_TRAINING_PHYSICS = PhysicsConfig(solver_iterations=4, ls_iterations=4)


#: Observation terms this player can build from a robot's sensors (names as in ``policy.json``).
#: The actor's observation terms of every policy, in order.
ACTOR_TERMS = ("base_ang_vel", "projected_gravity", "command", "joint_pos", "joint_vel", "last_action", "phase")
#: The terms a player builds: those and, after them under the steered clock, its rate.
KNOWN_TERMS = (*ACTOR_TERMS, "clock_rate")


def actor_term_sizes(nj: int) -> dict[str, int]:
    """Columns of each actor observation term for a robot of ``nj`` joints."""
    return {"base_ang_vel": 3, "projected_gravity": 3, "command": 3, "joint_pos": nj, "joint_vel": nj,
            "last_action": nj, "phase": 2, "clock_rate": 1}


def actor_observation(terms: tuple[str, ...] | list[str], *, base_quat_wxyz: np.ndarray, base_ang_vel: np.ndarray,
                      command: np.ndarray, joint_pos: np.ndarray, joint_vel: np.ndarray, q_nominal: np.ndarray,
                      last_action: np.ndarray, frame: np.ndarray | int, cycle_frames: np.ndarray | int,
                      clock_rate: np.ndarray | float = 1.0) -> list[np.ndarray]:
    """The actor's observation blocks for ``terms`` (names of :data:`KNOWN_TERMS`), each ``(N, size)``, in order:
    what training feeds the policy and every player must feed it too.

    Args:
        base_quat_wxyz: ``(N, 4)`` base orientation, world frame.
        base_ang_vel: ``(N, 3)`` base angular velocity, base frame [rad/s].
        command: ``(N, 3)`` commanded vx [m/s], vy [m/s], wz [rad/s].
        joint_pos, joint_vel: ``(N, nj)`` [rad], [rad/s]; ``q_nominal``: ``(nj,)`` [rad] (joint_pos is
            observed relative to it).
        last_action: ``(N, nj)`` the previous raw action.
        frame, cycle_frames: the reference frame in force and the cycle's length; the phase is observed
            as (sin, cos) of 2 pi frame / cycle_frames.
        clock_rate: ``(N,)`` the steered clock's phase rate (multiples of the reference's; the term ``clock_rate``).
    """
    angle = 2 * np.pi * np.asarray(frame, dtype=float) / np.asarray(cycle_frames, dtype=float)
    n = len(base_quat_wxyz)
    make = {
        "base_ang_vel": lambda: base_ang_vel,
        "projected_gravity": lambda: projected_gravity(base_quat_wxyz),
        "command": lambda: command,
        "joint_pos": lambda: joint_pos - q_nominal,
        "joint_vel": lambda: joint_vel,
        "last_action": lambda: last_action,
        "phase": lambda: np.stack(np.broadcast_arrays(np.sin(angle), np.cos(angle)), axis=-1).reshape(n, 2),
        "clock_rate": lambda: np.broadcast_to(np.asarray(clock_rate, dtype=float), (n,)).reshape(n, 1),
    }
    return [np.asarray(make[t](), dtype=float).reshape(n, -1) for t in terms]


def zero_action_targets(action_offset: str, q_nominal: np.ndarray, q_ref: np.ndarray,
                        anchor_share: float = 1.0) -> np.ndarray:
    """Joint targets of a zero action [rad], shaped like ``q_ref`` (the reference's joints at the phase, (nj,) or
    (N, nj)), for ``action_offset`` ``"nominal"`` (q_nominal), ``"reference"`` (q_ref) or ``"adaptive"``
    (q_nominal + anchor_share (q_ref - q_nominal)): the one definition training and the controller share."""
    if action_offset == "nominal":
        return np.broadcast_to(q_nominal, np.shape(q_ref))
    if action_offset == "reference":
        return q_ref
    return q_nominal + anchor_share * (q_ref - q_nominal)


@dataclass(frozen=True)
class PolicyInfo:
    """What ``policy.json`` says about a policy (see ``docs/robustness.md`` for the fields).

    Attributes:
        robot: robot name; model_hash: hash of the model it was trained on.
        joint_names: joints in action and observation order.
        q_nominal: nominal posture [rad]; action_scale: [rad] per unit action.
        action_offset: ``"nominal"``, ``"reference"`` (targets around the reference's frame) or ``"adaptive"``
            (targets around q_nominal + anchor_share (reference frame - q_nominal)).
        anchor_share: the adaptive anchor's reference share in [0, 1] (1 for the other offsets).
        cycle_q: ``(frames, nj)`` the reference's steady cycle [rad].
        control_dt: control period [s].
        actor_terms: ``(name, size)`` of the observation blocks, in order.
        target: the commanded (vx, vy, wz) it was trained for.
        step_period_s, swing_height_m, double_support: the reference's gait (for the walking statistics).
        imitated: indices of the imitated joints.
        initial_state: per cycle frame: base height [m], base-frame linear and angular velocity, joint
            velocities (training's reference state initialisation), or None (start at rest).
        library: for a command-box policy, the gait library it was trained on (``library.npz`` beside
            ``policy.json``): the reference cycle then depends on the command; ``cycle_q`` and
            ``initial_state`` are those of ``target``.
        training_physics: the physics it was trained on (policies exported before it was recorded:
            Newton at 4 iterations, 5 ms).
        clock_rate_range: under the learned or steered clock (``policy.json``'s ``clock``), the rates its last
            action sets (:func:`gaitref.simulation.timing.phase_rate` or, steered,
            :func:`gaitref.simulation.timing.steered_rate`, with ``clock_gain``); None: the phase advances one frame
            per control step.
        clock_kind: ``"reference"``, ``"learned"`` or ``"steered"`` (:data:`gaitref.simulation.timing.CLOCKS`).
        clock_start_rate: the steered clock's rate at the start (training's critic chose it).
    """

    robot: str
    model_hash: str
    joint_names: tuple[str, ...]
    q_nominal: np.ndarray
    action_scale: float
    action_offset: str
    cycle_q: np.ndarray
    control_dt: float
    actor_terms: tuple[tuple[str, int], ...]
    target: np.ndarray
    step_period_s: float
    swing_height_m: float
    imitated: np.ndarray
    double_support: float = 0.2
    initial_state: dict[str, np.ndarray] | None = None
    library: Any = None
    #: how a command beyond the library's reachable box finds its reference (``GaitLibrary.reference_commands``)
    library_reach: str = "box"
    training_physics: PhysicsConfig = LEGACY_TRAINING_PHYSICS
    anchor_share: float = 1.0
    clock_rate_range: tuple[float, float] | None = None
    clock_gain: float = CLOCK_GAIN
    clock_kind: str = "reference"
    clock_start_rate: float = 1.0

    def at_command(self, command: np.ndarray) -> PolicyInfo:
        """This info with the reference cycle and initial states of ``command`` (a command-box policy's
        library blend); itself for a single-reference policy."""
        if self.library is None:
            return self
        q, init = _library_cycle(self.library, command, self.library_reach)
        return replace(self, cycle_q=q, initial_state=init)

    @property
    def nj(self) -> int:
        return len(self.joint_names)

    @property
    def obs_size(self) -> int:
        return sum(n for _, n in self.actor_terms)

    @property
    def num_actions(self) -> int:
        """The network's outputs: a target per joint, and the phase rate under the learned clock."""
        return self.nj + (1 if self.clock_rate_range is not None else 0)


def _array(meta: dict[str, Any], key: str, shape: tuple[int | None, ...], where: str) -> np.ndarray:
    try:
        a = np.asarray(meta[key], dtype=float)
    except KeyError:
        raise PlayerError(f"{where}: no {key!r}") from None
    except (TypeError, ValueError):
        raise PlayerError(f"{where}: {key!r} is not an array of numbers") from None
    if a.ndim != len(shape) or any(s is not None and s != n for s, n in zip(shape, a.shape, strict=True)):
        raise PlayerError(f"{where}: {key!r} has shape {a.shape}, expected {shape}")
    if not np.all(np.isfinite(a)):
        raise PlayerError(f"{where}: {key!r} holds NaN or infinity")
    return a


def read_policy_info(path: str | Path) -> PolicyInfo:
    """Read and check ``policy.json``; a :class:`PlayerError` names the first problem."""
    path = Path(path)
    try:
        meta = json.loads(path.read_text())
    except OSError as e:
        raise PlayerError(f"cannot read {path}: {e.strerror or e}") from e
    except (ValueError, UnicodeDecodeError) as e:
        raise PlayerError(f"{path} is not valid JSON: {e}") from e
    where = str(path)
    if not isinstance(meta, dict):
        raise PlayerError(f"{where}: not a JSON object")
    names = meta.get("joint_names")
    if not isinstance(names, list) or not names or not all(isinstance(n, str) for n in names):
        raise PlayerError(f"{where}: 'joint_names' must be a list of joint names")
    nj = len(names)
    for key in ("robot", "model_hash"):
        if not isinstance(meta.get(key), str):
            raise PlayerError(f"{where}: {key!r} must be a string")
    offset = meta.get("action_offset", "nominal")
    if offset not in ("nominal", "reference", "adaptive"):
        raise PlayerError(f"{where}: unknown action_offset {offset!r}")
    share = meta.get("anchor_share", 1.0)
    if offset == "adaptive" and (not is_number(share) or not 0.0 <= share <= 1.0):
        raise PlayerError(f"{where}: 'anchor_share' must be a number in [0, 1]")
    scale = meta.get("action_scale")
    if not is_number(scale) or not 0 < scale < 10:
        raise PlayerError(f"{where}: 'action_scale' must be a number in (0, 10)")
    rate = meta.get("control_rate_hz")
    if not is_number(rate) or not 1 <= rate <= 10_000:
        raise PlayerError(f"{where}: 'control_rate_hz' must be a number in [1, 10000]")
    try:
        terms = tuple((str(n), int(s)) for n, s in meta["observation"]["actor"])
    except (KeyError, TypeError, ValueError):
        raise PlayerError(f"{where}: 'observation.actor' must list [name, size] pairs") from None
    unknown = [n for n, _ in terms if n not in KNOWN_TERMS]
    if unknown:
        raise PlayerError(f"{where}: observation terms {unknown} are unknown to this player "
                          f"(it builds {', '.join(KNOWN_TERMS)})")
    sizes = actor_term_sizes(nj)
    wrong = [f"{n} ({s}, expected {sizes[n]})" for n, s in terms if s != sizes[n]]
    if wrong:
        raise PlayerError(f"{where}: observation term sizes do not match {nj} joints: {', '.join(wrong)}")
    target = _array(meta, "target", (3,), where)
    lib = init = None
    reach = "box"
    if "library" in meta:  # a command-box policy: its reference comes from the library beside it
        from gaitref.authoring import library

        lib_path = path.parent / "library.npz"
        try:
            lib = library.load(lib_path)
        except library.LibraryError as e:
            raise PlayerError(f"{where}: a command-box policy needs its gait library beside it: {e}") from None
        want = meta["library"].get("content_hash") if isinstance(meta["library"], dict) else None
        if lib.meta.get("content_hash") != want:
            raise PlayerError(f"{lib_path} is not the library this policy was trained on (content hash differs)")
        if lib.joint_names != tuple(names):
            raise PlayerError(f"{lib_path}: its joints are not the policy's")
        reach = meta["library"].get("reach", "box")  # absent: a policy from before --reach
        if reach not in library.REACHES:
            raise PlayerError(f"{where}: library 'reach' must be one of {', '.join(library.REACHES)}")
        cycle, init = _library_cycle(lib, target, reach)
    else:
        cycle = _array(meta, "reference_cycle_joint_pos", (None, nj), where)
    if len(cycle) < 1:
        raise PlayerError(f"{where}: 'reference_cycle_joint_pos' is empty")
    gait = meta.get("gait", {})
    step_period = gait.get("step_period_s", 0.3) if isinstance(gait, dict) else 0.3
    swing = gait.get("swing_height_m", 0.0) if isinstance(gait, dict) else 0.0
    double_support = gait.get("double_support", 0.2) if isinstance(gait, dict) else 0.2  # 0.2: older files
    if not is_number(double_support) or not 0.0 <= double_support <= 0.8:
        raise PlayerError(f"{where}: gait 'double_support' must be a number in [0, 0.8]")
    imitated = np.asarray(meta.get("imitated_joints", list(range(nj))), dtype=int)
    if imitated.ndim != 1 or np.any(imitated < 0) or np.any(imitated >= nj):
        raise PlayerError(f"{where}: 'imitated_joints' must be joint indices")
    if lib is None and isinstance(meta.get("reference_cycle_state"), dict):
        s, f = meta["reference_cycle_state"], len(cycle)
        init = {k: _array(s, k, shape, f"{where} reference_cycle_state") for k, shape in
                (("base_height_m", (f,)), ("base_lin_vel", (f, 3)), ("base_ang_vel", (f, 3)), ("joint_vel", (f, nj)))}
    kind, rates, gain, start = _clock(meta.get("clock"), where)
    if ("clock_rate" in [n for n, _ in terms]) != (kind == "steered"):
        raise PlayerError(f"{where}: the observation term 'clock_rate' goes with a steered clock, and only with it")
    physics = LEGACY_TRAINING_PHYSICS
    if "training_physics" in meta:
        try:
            physics = PhysicsConfig(**meta["training_physics"])
        except (TypeError, ValueError) as e:
            raise PlayerError(f"{where}: invalid 'training_physics': {e}") from None
    return PolicyInfo(
        robot=meta["robot"], model_hash=meta["model_hash"], joint_names=tuple(names),
        q_nominal=_array(meta, "q_nominal", (nj,), where), action_scale=float(scale), action_offset=offset,
        cycle_q=cycle, control_dt=1.0 / float(rate), actor_terms=terms,
        target=target, step_period_s=float(step_period), swing_height_m=float(swing),
        imitated=imitated, initial_state=init, library=lib, library_reach=reach, training_physics=physics,
        double_support=float(double_support), anchor_share=float(share) if offset == "adaptive" else 1.0,
        clock_rate_range=rates, clock_gain=gain, clock_kind=kind, clock_start_rate=start,
    )


def _clock(clock: Any, where: str) -> tuple[str, tuple[float, float] | None, float, float]:
    """``policy.json``'s ``clock`` (absent: the reference's) as (kind, rate range or None, gain, start rate)."""
    if clock is None:
        return "reference", None, CLOCK_GAIN, 1.0
    if not isinstance(clock, dict) or clock.get("kind") not in CLOCKS:
        raise PlayerError(f"{where}: 'clock' must be an object with kind {', '.join(map(repr, CLOCKS))}")
    if clock["kind"] == "reference":
        return "reference", None, CLOCK_GAIN, 1.0
    rates, gain = clock.get("rate_range"), clock.get("gain")
    if not (isinstance(rates, list) and len(rates) == 2 and all(is_number(r) for r in rates)
            and -10 <= rates[0] <= rates[1] <= 10):
        raise PlayerError(f"{where}: clock 'rate_range' must be [lo, hi] with -10 <= lo <= hi <= 10")
    if not is_number(gain) or not 0 < gain <= 10:
        raise PlayerError(f"{where}: clock 'gain' must be a number in (0, 10]")
    start = clock.get("start_rate", 1.0)
    if not is_number(start) or not rates[0] <= start <= rates[1]:
        raise PlayerError(f"{where}: clock 'start_rate' must be a number within its rate_range")
    return clock["kind"], (float(rates[0]), float(rates[1])), float(gain), float(start)


def _library_cycle(lib: Any, command: np.ndarray, reach: str) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Joint positions ``(F, nj)`` and initial states of a library's cycle at ``command`` under ``reach``
    (velocities in each frame's heading frame, as training's reference state initialisation)."""
    from gaitref.authoring.library import in_heading_frame

    c = lib.at(*lib.reference_commands(np.asarray(command, dtype=float)[None], reach=reach)[0])
    return c.joint_pos, {"base_height_m": c.base_pos[:, 2], "joint_vel": c.joint_vel,
                         "base_lin_vel": in_heading_frame(c.base_yaw, c.base_lin_vel),
                         "base_ang_vel": in_heading_frame(c.base_yaw, c.base_ang_vel)}


def trained_robot_spec(config: dict[str, Any]) -> str | None:
    """The robot spec a run folder's ``config.json`` (``config``) says it was trained with: None for a built-in
    robot (its name is enough) and for runs from before the file recorded it (``robot_spec``)."""
    from gaitref.robot import BUILTIN_ROBOTS

    spec = config.get("robot_spec")
    return spec if config.get("robot") not in BUILTIN_ROBOTS and isinstance(spec, str) else None


def policy_files(path: str | Path) -> tuple[Path, Path]:
    """``(policy.onnx, policy.json)`` of a run folder, a policy folder, or a ``policy.onnx`` path."""
    path = Path(path)
    if path.is_dir():
        onnx_path = path / "policy.onnx"
    elif path.suffix == ".onnx":
        onnx_path = path
    else:
        raise PlayerError(f"{path}: pass a run folder or a .onnx policy (not found or not .onnx)")
    if not onnx_path.is_file():
        raise PlayerError(f"{onnx_path}: no such file (a run exports policy.onnx when its training ends)")
    meta = onnx_path.with_suffix(".json")
    if not meta.is_file():
        raise PlayerError(f"{meta}: no such file (policy.json must sit beside policy.onnx)")
    return onnx_path, meta


def projected_gravity(quat_wxyz: np.ndarray) -> np.ndarray:
    """The unit gravity vector (0, 0, -1) expressed in the base frame, for one ``(4,)`` or ``(N, 4)`` base
    orientation (w, x, y, z; normalised first, as an IMU's quaternion may not be)."""
    q = np.asarray(quat_wxyz, dtype=float)
    batch = np.atleast_2d(q)
    g = quat_rotate_inverse(batch / np.linalg.norm(batch, axis=1, keepdims=True),
                            np.broadcast_to([0.0, 0.0, -1.0], (len(batch), 3)))
    return g if q.ndim == 2 else g[0]
