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
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from gaitref._version import __version__
from gaitref.atomic import atomic_output, check_writable
from gaitref.authoring.gait import MAX_FRAMES, GaitParams
from gaitref.authoring.keyframes import KEYFRAME_COLUMNS, interpolate, plan_keyframes
from gaitref.errors import GaitParamError, IKError, ReferenceFileError
from gaitref.robot import Robot
from gaitref.validate import number_problem, string_list_problem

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


def content_hash(arrays: dict[str, np.ndarray], meta: dict[str, Any]) -> str:
    """SHA-256 over every array (name, dtype, shape, bytes) and the metadata without ``content_hash``."""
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
    from gaitref.authoring.ik import solve_path

    kf = plan_keyframes(params)
    path = interpolate(params, kf)
    return kf, path, solve_path(robot, path)


_COMMAND_UNITS = {"vx": "m/s", "vy": "m/s", "wz": "rad/s", "swing_height": "m", "body_height": "m",
                  "foot_spacing": "m", "step_period": "s", "double_support": ""}


def reachable_range(robot: Robot, params: GaitParams, field: str, *, iterations: int = 14,
                    cancelled: Callable[[], bool] | None = None) -> tuple[float, float]:
    """Range of ``field`` (others fixed) over which IK realises every frame.

    From a known-reachable anchor (0 for the command, the robot default otherwise), each side
    is bracketed by doubling a step (from 0.05) up to the requested magnitude, then bisected.
    Uses two cycles. The requested value only bounds the search, so an absurd request still
    reports the true range. ``cancelled`` is asked before every IK solve: once it says True, the
    search stops and returns (NaN, NaN).
    """
    base = params.with_(cycles=2)
    anchor = 0.0 if field in ("vx", "vy", "wz") else float(robot.spec.gait_defaults.get(field, getattr(params, field)))

    class _Cancelled(Exception):
        pass

    def ok(value: float) -> bool:
        if cancelled is not None and cancelled():
            raise _Cancelled
        try:
            _solve(robot, base.with_(**{field: value}))
            return True
        except (IKError, GaitParamError):
            return False

    try:
        return _search(ok, anchor, span=max(abs(getattr(params, field) - anchor), abs(anchor), 1.0),
                       iterations=iterations)
    except _Cancelled:
        return (math.nan, math.nan)


def _search(ok: Callable[[float], bool], anchor: float, *, span: float, iterations: int) -> tuple[float, float]:
    """:func:`reachable_range`'s bracketing and bisection on both sides of ``anchor``."""
    if not ok(anchor):
        return (math.nan, math.nan)
    bounds = []
    for direction in (-1.0, 1.0):
        good, step = anchor, 0.05
        bad = None
        while bad is None:
            trial = anchor + direction * min(step, span)
            if ok(trial):
                good = trial
                if step >= span:
                    break
                step *= 2.0
            else:
                bad = trial
        if bad is not None:
            for _ in range(iterations):
                mid = 0.5 * (good + bad)
                good, bad = (mid, bad) if ok(mid) else (good, mid)
        bounds.append(good)
    return bounds[0], bounds[1]


def make_reference(robot: Robot, params: GaitParams, *, explain: bool = True) -> Reference:
    """Author a reference for ``robot`` from ``params``.

    Raises:
        IKError: a keyframed target is out of reach; the message names the frame, its time,
            the miss and (with ``explain``, about a second of IK searches) the reachable range of the
            commanded velocity components.
    """
    try:
        kf, path, sol = _solve(robot, params)
    except IKError as err:
        if not explain:
            raise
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
    from gaitref.rotations import yaw_quat_xyzw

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
    meta["content_hash"] = content_hash(arrays, meta)
    return Reference(arrays=arrays, meta=meta)


def retimed(robot: Robot, ref: Reference, step_period_s: float) -> Reference:
    """``ref``'s walk re-made at another step period [s], with the same steps.

    Every commanded velocity of ``ref.gait`` is scaled by the ratio of the step periods, so each step
    covers the same displacement and turn [m, rad] and keeps the keyframed shapes (swing height,
    double-support fraction, body height, foot spacing, cycles); only the rhythm changes. Solved by
    :func:`make_reference` (a new content hash). ``step_period_s`` must sample exactly (a multiple of
    ``ref.dt / 2``).
    """
    g = ref.gait
    k = g.step_period / step_period_s
    return make_reference(robot, g.with_(step_period=step_period_s, vx=g.vx * k, vy=g.vy * k, wz=g.wz * k))


def save(ref: Reference, path: str | Path) -> Path:
    """Validate ``ref`` (as :func:`load` would) and write it to ``path`` atomically.

    Raises:
        ReferenceFileError: an array or metadata field is invalid (e.g. NaN from IK); nothing is written
            and a previous file at ``path`` stays as it was.
    """
    path = check_writable(path)
    problem = validate(ref.arrays, ref.meta)
    if problem:
        raise ReferenceFileError(f"refusing to write {path}: {problem}")
    with atomic_output(path) as tmp, tmp.open("wb") as f:
        np.savez_compressed(f, meta=np.array(json.dumps(ref.meta, sort_keys=True)), **ref.arrays)
        f.flush()
        os.fsync(f.fileno())
    return path


def _fail(path: Path, why: str) -> ReferenceFileError:
    return ReferenceFileError(f"{path}: {why}")


_META_KEYS = frozenset({
    "format_version", "gaitref_version", "robot", "joint_names", "imitated_joints", "dt", "gait",
    "frames_per_cycle", "steady_cycle", "keyframe_columns", "ik", "content_hash",
})
_IK_NUMBERS = ("residual_max", "residual_mean", "iterations_mean", "joint_limit_margin", "speed_ratio_max")
_IK_JOINTS = ("joint_limit_margin_joint", "speed_ratio_joint")


def _meta_problem(meta: dict[str, Any], n: int) -> str | None:
    """Why the metadata of a reference with ``n`` frames is invalid: types, ranges, cross-references."""
    missing = sorted(_META_KEYS - set(meta))
    if missing:
        return f"metadata lacks {missing}"
    if meta["format_version"] not in SUPPORTED_VERSIONS or isinstance(meta["format_version"], bool):
        return (f"unknown format_version {meta['format_version']!r} (this gaitref reads {list(SUPPORTED_VERSIONS)}); "
                "re-create the file with `gaitref make`")
    robot = meta["robot"]
    if (not isinstance(robot, dict) or not isinstance(robot.get("name"), str) or not robot["name"]
            or not isinstance(robot.get("model_hash"), str)):
        return "metadata 'robot' must be {\"name\": str, \"model_hash\": str}"
    for key in ("gaitref_version", "content_hash"):
        if not isinstance(meta[key], str):
            return f"metadata {key!r} must be a string"
    joints = meta["joint_names"]
    problem = string_list_problem("metadata 'joint_names'", joints) or string_list_problem(
        "metadata 'imitated_joints'", meta["imitated_joints"])
    if problem:
        return problem
    stray = [j for j in meta["imitated_joints"] if j not in joints]
    if stray:
        return f"metadata 'imitated_joints' names joints that are not in 'joint_names': {stray}"
    if meta["keyframe_columns"] != list(KEYFRAME_COLUMNS):
        return f"metadata 'keyframe_columns' must be {list(KEYFRAME_COLUMNS)}"
    if not isinstance(meta["gait"], dict):
        return "metadata 'gait' must be a table of gait parameters"
    try:
        gait = GaitParams.from_dict(meta["gait"])
    except (GaitParamError, TypeError) as e:
        return f"invalid gait parameters: {e}"
    problem = number_problem("metadata 'dt'", meta["dt"], 0.0, 1.0, lo_open=True, why="s")
    if problem:
        return problem
    if abs(meta["dt"] - gait.dt) > 1e-12:
        return f"metadata 'dt' {meta['dt']} disagrees with the gait's dt {gait.dt}"
    fpc = meta["frames_per_cycle"]
    if not isinstance(fpc, int) or isinstance(fpc, bool) or fpc != gait.frames_per_cycle:
        return f"metadata 'frames_per_cycle' must be the gait's {gait.frames_per_cycle} (got {fpc!r})"
    sc = meta["steady_cycle"]
    if (not isinstance(sc, list) or len(sc) != 2 or not all(isinstance(x, int) and not isinstance(x, bool) for x in sc)
            or not 0 <= sc[0] < sc[1] <= n or sc[1] - sc[0] != fpc):
        return f"metadata 'steady_cycle' must be [start, start + {fpc}] within the {n} frames (got {sc!r})"
    ik = meta["ik"]
    if not isinstance(ik, dict):
        return "metadata 'ik' must be a table"
    for key in _IK_NUMBERS:
        problem = number_problem(f"metadata 'ik.{key}'", ik.get(key))
        if problem:
            return problem
    for key in _IK_JOINTS:
        if ik.get(key) not in joints:
            return f"metadata 'ik.{key}' must name one of the joints (got {ik.get(key)!r})"
    return None


def validate(arrays: dict[str, np.ndarray], meta: dict[str, Any]) -> str | None:
    """Why ``arrays`` and ``meta`` do not form a valid reference of format v1 (``None`` if they do).

    The one validation shared by :func:`save` (before writing) and :func:`load` (after reading).
    """
    if "time" not in arrays or "keyframes" not in arrays:
        return "missing arrays 'time' / 'keyframes'"
    n = len(arrays["time"])
    problem = _meta_problem(meta, n)
    if problem:
        return problem
    missing = set(ARRAY_FIELDS) - set(arrays)
    if missing:
        return f"missing arrays {sorted(missing)}"
    sizes = {"n": n, "j": len(meta["joint_names"]), "k": len(arrays["keyframes"])}
    for name, (kind, shape) in ARRAY_FIELDS.items():
        a = arrays[name]
        want = tuple(sizes[s] if isinstance(s, str) else s for s in shape)
        if a.dtype.kind != kind or a.shape != want:
            return f"array {name!r} has dtype {a.dtype} shape {a.shape}, expected kind {kind!r} shape {want}"
        if kind == "f" and not np.all(np.isfinite(a)):
            return f"array {name!r} contains NaN or infinite values"
    if list(arrays["joint_names"]) != list(meta["joint_names"]):
        return "joint_names array disagrees with the metadata"
    if n < 2 or np.any(np.diff(arrays["time"]) <= 0):
        return "time must hold at least two strictly increasing samples"
    if np.any((arrays["phase"] < 0) | (arrays["phase"] >= 1)):
        return "phase must lie in [0, 1)"
    if content_hash(arrays, meta) != meta["content_hash"]:
        return "content hash mismatch: the file was modified or is corrupt"
    return None


#: Largest array a reference file may declare (elements): MAX_FRAMES frames of up to 256 joints.
MAX_ARRAY_ELEMENTS = MAX_FRAMES * 256


def _read_arrays(path: Path) -> dict[str, np.ndarray]:
    """All members of the ``.npz`` at ``path``, after checking each header's dtype and size."""
    with zipfile.ZipFile(path) as zf:
        names = zf.namelist()
        if len(names) > 4 * len(ARRAY_FIELDS):
            raise ValueError(f"{len(names)} members, far more than a reference has")
        for member in names:
            if not member.endswith(".npy"):
                raise ValueError(f"member {member!r} is not a .npy array")
            with zf.open(member) as f:
                version = np.lib.format.read_magic(f)
                read_header = (np.lib.format.read_array_header_1_0 if version == (1, 0)
                               else np.lib.format.read_array_header_2_0)
                shape, _, dtype = read_header(f, max_header_size=10_000)
            if dtype.hasobject:
                raise ValueError(f"array {member[:-4]!r} holds Python objects (refused: files are never unpickled)")
            if math.prod(shape) > MAX_ARRAY_ELEMENTS:
                raise ValueError(f"array {member[:-4]!r} declares shape {shape}, larger than any reference")
    with np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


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
    """Read and validate a reference file; with ``robot``, also check it was made for that model.

    Never unpickles; any corruption (truncated, bit-flipped, crafted) is a :class:`ReferenceFileError`.
    """
    path = Path(path)
    if path.is_dir():
        raise _fail(path, "is a folder, not a reference file")
    if not path.is_file():
        raise _fail(path, "no such file")
    try:
        if not zipfile.is_zipfile(path):
            raise _fail(path, "not an .npz reference file (not a zip archive)")
        data = _read_arrays(path)
    except ReferenceFileError:
        raise
    except Exception as e:  # noqa: BLE001 - untrusted bytes fail inside zipfile/zlib/numpy's header parser
        # in many ways (zlib.error, BadZipFile, SyntaxError, TokenError, MemoryError, ...): all mean "corrupt"
        raise _fail(path, f"not a readable .npz reference file ({e.__class__.__name__}: {e})") from e
    if "meta" not in data:
        raise _fail(path, "no 'meta' entry: not a gaitref reference file")
    meta_arr = data.pop("meta")
    if meta_arr.dtype.kind != "U" or meta_arr.shape != ():
        raise _fail(path, "'meta' entry is not a JSON string")
    try:
        meta = json.loads(str(meta_arr))
    except (json.JSONDecodeError, RecursionError) as e:
        raise _fail(path, f"metadata is not valid JSON ({e})") from e
    if not isinstance(meta, dict):
        raise _fail(path, "metadata is not a JSON object")
    problem = validate(data, meta)
    if problem:
        raise _fail(path, problem)
    if robot is not None:
        if meta["robot"]["name"] != robot.name:
            raise _fail(path, f"made for robot {meta['robot']['name']!r}, not {robot.name!r}")
        if tuple(meta["joint_names"]) != robot.joint_names:
            raise _fail(path, f"joint names do not match robot {robot.name!r}")
        if meta["robot"].get("model_hash") != robot.model_hash:
            raise _fail(path, f"made for another version of the {robot.name!r} model (model hash differs); "
                              "re-create it with `gaitref make`")
    return Reference(arrays=data, meta=meta)
