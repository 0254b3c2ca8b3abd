"""The reference: authoring (keyframes -> splines -> IK), the ``.npz`` file (format v1), loading.

A reference file is a plain ``.npz`` readable with ``numpy.load(path, allow_pickle=False)``;
``docs/reference_format.md`` specifies its fields. :func:`load` validates everything and
raises :class:`~gaitref.errors.ReferenceFileError` with a message on any mismatch. Writes are
atomic: a temporary file in the target folder, renamed into place once complete.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from gaitref._version import __version__
from gaitref.atomic import atomic_output
from gaitref.errors import GaitParamError, IKError, ReferenceFileError
from gaitref.gait import GaitParams
from gaitref.keyframes import KEYFRAME_COLUMNS, interpolate, plan_keyframes
from gaitref.robot import Robot

FORMAT_VERSION = 1
SUPPORTED_VERSIONS = (1,)

#: Array fields of format v1: name -> (dtype kind, shape with symbols n frames, j joints, k keyframes).
ARRAY_FIELDS: dict[str, tuple[str, tuple[str | int, ...]]] = {
    "time": ("f", ("n",)),
    "phase": ("f", ("n",)),
    "base_pos": ("f", ("n", 3)),
    "base_quat_xyzw": ("f", ("n", 4)),
    "base_lin_vel": ("f", ("n", 3)),
    "base_ang_vel": ("f", ("n", 3)),
    "joint_pos": ("f", ("n", "j")),
    "joint_vel": ("f", ("n", "j")),
    "foot_pos": ("f", ("n", 2, 3)),
    "foot_yaw": ("f", ("n", 2)),
    "contact": ("b", ("n", 2)),
    "ik_residual": ("f", ("n",)),
    "keyframes": ("f", ("k", len(KEYFRAME_COLUMNS))),
    "joint_names": ("U", ("j",)),
}


@dataclass(frozen=True)
class Reference:
    """A gait reference: arrays as in :data:`ARRAY_FIELDS` and its metadata dict."""

    arrays: dict[str, np.ndarray]
    meta: dict[str, Any]

    def __getattr__(self, name: str) -> np.ndarray:
        arrays = self.__dict__.get("arrays", {})
        if name in arrays:
            return arrays[name]
        raise AttributeError(name)

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(self.meta["joint_names"])

    @property
    def base_yaw(self) -> np.ndarray:
        """Unwrapped base yaw ``(n,)`` [rad] from ``base_quat_xyzw`` (the base only yaws)."""
        q = self.arrays["base_quat_xyzw"]
        return np.unwrap(2 * np.arctan2(q[:, 2], q[:, 3]))

    @property
    def dt(self) -> float:
        return float(self.meta["dt"])

    @property
    def gait(self) -> GaitParams:
        return GaitParams.from_dict(self.meta["gait"])

    @property
    def n_frames(self) -> int:
        return len(self.arrays["time"])

    @property
    def duration(self) -> float:
        return self.n_frames * self.dt

    @property
    def imitated_index(self) -> np.ndarray:
        names = self.joint_names
        return np.array([names.index(j) for j in self.meta["imitated_joints"]])

    def summary(self) -> dict[str, Any]:
        """The figures ``gaitref make`` and ``gaitref info`` print."""
        g = self.meta["gait"]
        return {
            "robot": self.meta["robot"]["name"],
            "command": f"vx={g['vx']:+.2f} m/s  vy={g['vy']:+.2f} m/s  wz={g['wz']:+.2f} rad/s",
            "duration": f"{self.duration:.2f} s ({g['cycles']} cycles of {2 * g['step_period']:.2f} s)",
            "frames": f"{self.n_frames} at {1 / self.dt:.0f} Hz, {len(self.joint_names)} joints",
            "ik residual max": f"{self.meta['ik']['residual_max']:.2e} (m / rad)",
            "joint-limit margin": f"{self.meta['ik']['joint_limit_margin']:.3f} rad "
                                  f"({self.meta['ik']['joint_limit_margin_joint']})",
            "peak joint speed": f"{self.meta['ik']['speed_ratio_max'] * 100:.0f} % of the servo limit "
                                f"({self.meta['ik']['speed_ratio_joint']})",
            "format": f"v{self.meta['format_version']}, gaitref {self.meta['gaitref_version']}",
        }


def _content_hash(arrays: dict[str, np.ndarray], meta: dict[str, Any]) -> str:
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(f"{name}|{a.dtype.str}|{a.shape}|".encode())
        h.update(a.tobytes())
    body = {k: v for k, v in meta.items() if k != "content_hash"}
    h.update(json.dumps(body, sort_keys=True).encode())
    return "sha256:" + h.hexdigest()


def _ik_stats(robot: Robot, q: np.ndarray, qd: np.ndarray, residual: np.ndarray, iters: np.ndarray) -> dict[str, Any]:
    margin = np.minimum(q - robot.q_min, robot.q_max - q).min(axis=0)
    j_margin = int(np.argmin(margin))
    ratio = (np.abs(qd) / robot.v_max).max(axis=0)
    j_speed = int(np.argmax(ratio))
    return {
        "residual_max": float(residual.max()),
        "residual_mean": float(residual.mean()),
        "iterations_mean": float(iters.mean()),
        "joint_limit_margin": float(margin[j_margin]),
        "joint_limit_margin_joint": robot.joint_names[j_margin],
        "speed_ratio_max": float(ratio[j_speed]),
        "speed_ratio_joint": robot.joint_names[j_speed],
    }


def _solve(robot: Robot, params: GaitParams) -> tuple[Any, Any, Any]:
    from gaitref.ik import solve_path

    kf = plan_keyframes(params)
    path = interpolate(params, kf)
    return kf, path, solve_path(robot, path)


_COMMAND_UNITS = {"vx": "m/s", "vy": "m/s", "wz": "rad/s", "swing_height": "m", "body_height": "m",
                  "foot_spacing": "m", "step_period": "s", "double_support": ""}


def reachable_range(robot: Robot, params: GaitParams, field: str, *, iterations: int = 14) -> tuple[float, float]:
    """Range of ``field`` (others fixed) over which IK realises every frame, by bisection.

    Searches from a known-reachable anchor (0 for the command, the robot default otherwise)
    on both sides up to the requested magnitude or twice the anchor. Uses two cycles.
    """
    base = params.with_(cycles=2)
    anchor = 0.0 if field in ("vx", "vy", "wz") else float(robot.spec.gait_defaults.get(field, getattr(params, field)))

    def ok(value: float) -> bool:
        try:
            _solve(robot, base.with_(**{field: value}))
            return True
        except (IKError, GaitParamError):
            return False

    if not ok(anchor):
        return (math.nan, math.nan)
    span = max(abs(getattr(params, field) - anchor), abs(anchor), 1.0)
    bounds = []
    for direction in (-1.0, 1.0):
        good, bad = anchor, anchor + direction * span
        if ok(bad):
            bounds.append(bad)
            continue
        for _ in range(iterations):
            mid = 0.5 * (good + bad)
            good, bad = (mid, bad) if ok(mid) else (good, mid)
        bounds.append(good)
    return bounds[0], bounds[1]


def make_reference(robot: Robot, params: GaitParams) -> Reference:
    """Author a reference for ``robot`` from ``params``.

    Raises:
        IKError: a keyframed target is out of reach; the message names the frame, its time,
            the miss and the reachable range of the commanded velocity components.
    """
    try:
        kf, path, sol = _solve(robot, params)
    except IKError as err:
        fields = [f for f in ("vx", "vy", "wz") if getattr(params, f) != 0.0] or ["body_height"]
        parts = []
        for f in fields:
            lo, hi = reachable_range(robot, params, f)
            if math.isfinite(lo):
                parts.append(f"reachable {f} in [{lo:+.2f}, {hi:+.2f}] {_COMMAND_UNITS.get(f, '')}".rstrip())
        err.reachable = "; ".join(parts) + " with the other parameters unchanged" if parts else ""
        raise
    q = sol.q
    qd = np.gradient(q, params.dt, axis=0)
    from gaitref.ik import yaw_quat_xyzw

    arrays = {
        "time": path.time,
        "phase": path.phase,
        "base_pos": path.base_pos,
        "base_quat_xyzw": yaw_quat_xyzw(path.base_yaw),
        "base_lin_vel": path.base_lin_vel,
        "base_ang_vel": path.base_ang_vel,
        "joint_pos": q,
        "joint_vel": qd,
        "foot_pos": path.foot_pos,
        "foot_yaw": path.foot_yaw,
        "contact": path.contact,
        "ik_residual": sol.residual,
        "keyframes": kf.table,
        "joint_names": np.array(robot.joint_names),
    }
    fpc = params.frames_per_cycle
    meta: dict[str, Any] = {
        "format_version": FORMAT_VERSION,
        "gaitref_version": __version__,
        "robot": {"name": robot.name, "model_hash": robot.model_hash},
        "joint_names": list(robot.joint_names),
        "imitated_joints": list(robot.spec.imitated),
        "dt": params.dt,
        "gait": params.to_dict(),
        "frames_per_cycle": fpc,
        "steady_cycle": [fpc, 2 * fpc],
        "keyframe_columns": list(KEYFRAME_COLUMNS),
        "ik": _ik_stats(robot, q, qd, sol.residual, sol.iterations),
    }
    meta["content_hash"] = _content_hash(arrays, meta)
    return Reference(arrays=arrays, meta=meta)


def check_writable(path: str | Path) -> Path:
    """Raise ReferenceFileError unless ``path`` can be written (its folder exists and is writable)."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if path.is_dir():
        raise ReferenceFileError(f"cannot write {path}: it is a folder")
    if not folder.is_dir():
        raise ReferenceFileError(f"cannot write {path}: folder {folder} does not exist")
    if not os.access(folder, os.W_OK):
        raise ReferenceFileError(f"cannot write {path}: folder {folder} is not writable")
    return path


def save(ref: Reference, path: str | Path) -> Path:
    """Write ``ref`` to ``path`` atomically (temporary file in the same folder, then rename)."""
    path = check_writable(path)
    with atomic_output(path) as tmp, tmp.open("wb") as f:
        np.savez_compressed(f, meta=np.array(json.dumps(ref.meta, sort_keys=True)), **ref.arrays)
        f.flush()
        os.fsync(f.fileno())
    return path


def _fail(path: Path, why: str) -> ReferenceFileError:
    return ReferenceFileError(f"{path}: {why}")


def load_with_robot(path: str | Path, robot: str | Path | None = None) -> tuple[Reference, Robot]:
    """Load a reference and its robot: ``robot`` (name or spec path), else the built-in robot it names."""
    from gaitref.robot import BUILTIN_ROBOTS, load_robot

    meta = load(path).meta
    name = robot if robot is not None else meta["robot"]["name"]
    if robot is None and name not in BUILTIN_ROBOTS:
        raise ReferenceFileError(f"{path}: made for robot {name!r}, which is not built in: "
                                 "pass --robot path/to/spec.toml")
    r = load_robot(name)
    return load(path, r), r


def load(path: str | Path, robot: Robot | None = None) -> Reference:
    """Read and validate a reference file; with ``robot``, also check it was made for that model."""
    path = Path(path)
    if not path.is_file():
        raise _fail(path, "no such file")
    if not zipfile.is_zipfile(path):
        raise _fail(path, "not an .npz reference file (not a zip archive)")
    try:
        with np.load(path, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as e:
        raise _fail(path, f"not a readable .npz reference file ({e.__class__.__name__}: {e})") from e
    if "meta" not in data:
        raise _fail(path, "no 'meta' entry: not a gaitref reference file")
    try:
        meta = json.loads(str(data.pop("meta")))
    except (json.JSONDecodeError, TypeError) as e:
        raise _fail(path, f"metadata is not valid JSON ({e})") from e
    if not isinstance(meta, dict):
        raise _fail(path, "metadata is not a JSON object")
    version = meta.get("format_version")
    if version not in SUPPORTED_VERSIONS:
        raise _fail(path, f"unknown format_version {version!r} (this gaitref reads {list(SUPPORTED_VERSIONS)}); "
                          "re-create the file with `gaitref make`")
    for key in ("robot", "joint_names", "imitated_joints", "dt", "gait", "ik", "content_hash", "steady_cycle"):
        if key not in meta:
            raise _fail(path, f"metadata lacks {key!r}")
    missing = set(ARRAY_FIELDS) - set(data)
    if missing:
        raise _fail(path, f"missing arrays {sorted(missing)}")
    n, j, k = len(data["time"]), len(meta["joint_names"]), len(data["keyframes"])
    sizes = {"n": n, "j": j, "k": k}
    for name, (kind, shape) in ARRAY_FIELDS.items():
        a = data[name]
        want = tuple(sizes[s] if isinstance(s, str) else s for s in shape)
        if a.dtype.kind != kind or a.shape != want:
            raise _fail(path, f"array {name!r} has dtype {a.dtype} shape {a.shape}, "
                              f"expected kind {kind!r} shape {want}")
        if kind == "f" and not np.all(np.isfinite(a)):
            raise _fail(path, f"array {name!r} contains NaN or infinite values")
    if list(data["joint_names"]) != list(meta["joint_names"]):
        raise _fail(path, "joint_names array disagrees with the metadata")
    if n < 2 or np.any(np.diff(data["time"]) <= 0):
        raise _fail(path, "time must hold at least two strictly increasing samples")
    if np.any((data["phase"] < 0) | (data["phase"] >= 1)):
        raise _fail(path, "phase must lie in [0, 1)")
    if _content_hash(data, meta) != meta["content_hash"]:
        raise _fail(path, "content hash mismatch: the file was modified or is corrupt")
    try:
        GaitParams.from_dict(meta["gait"])
    except (GaitParamError, TypeError) as e:
        raise _fail(path, f"invalid gait parameters: {e}") from e
    if robot is not None:
        if meta["robot"]["name"] != robot.name:
            raise _fail(path, f"made for robot {meta['robot']['name']!r}, not {robot.name!r}")
        if tuple(meta["joint_names"]) != robot.joint_names:
            raise _fail(path, f"joint names do not match robot {robot.name!r}")
        if meta["robot"].get("model_hash") != robot.model_hash:
            raise _fail(path, f"made for another version of the {robot.name!r} model (model hash differs); "
                              "re-create it with `gaitref make`")
    return Reference(arrays=data, meta=meta)
