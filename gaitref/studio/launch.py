"""What ``gaitref studio PATH`` opens: a reference, a gait library, or a policy, and the robot of each."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from gaitref.errors import GaitrefError
from gaitref.studio.session import AuthorSession, robot_argument


@dataclass(frozen=True)
class StudioInputs:
    """The studio's start: the authoring session, and a library or a policy (onnx path, PolicyInfo) to show."""

    session: AuthorSession
    library: Any = None
    policy: tuple[Path, Any] | None = None
    what: str = ""


def open_inputs(path: str | Path | None, robot: str | None = None) -> StudioInputs:
    """Read ``path`` (None, a reference or library ``.npz``, a run folder or a ``policy.onnx``) for ``robot``
    (None: mos, or the robot the file names).

    Raises:
        GaitrefError: the file cannot be read, or it is for another robot than ``robot``.
    """
    from gaitref.robot import BUILTIN_ROBOTS, load_robot

    if path is None:
        name = robot or "mos"
        return StudioInputs(session=AuthorSession(load_robot(name), robot_argument(name)), what=f"authoring for {name}")
    p = Path(path).expanduser()
    if not p.exists():
        raise GaitrefError(f"{p}: no such file or folder")
    if p.is_dir() or p.suffix == ".onnx":
        from gaitref.deploy import policy_file

        onnx, meta = policy_file.policy_files(p)
        info = policy_file.read_policy_info(meta)
        name = robot if robot is not None else info.robot
        if robot is None and name not in BUILTIN_ROBOTS:
            raise GaitrefError(f"the policy is for robot {name!r}, which is not built in: pass --robot spec.toml")
        r = load_robot(name)
        if r.model_hash != info.model_hash:
            raise GaitrefError(f"the policy was trained on another model of {info.robot!r} (model hash differs): "
                               "pass the robot spec it was trained with")
        from gaitref.authoring.gait import GaitParams

        params = GaitParams.for_robot(r.spec.gait_defaults, vx=float(info.target[0]), vy=float(info.target[1]),
                                      wz=float(info.target[2]))
        return StudioInputs(session=AuthorSession(r, robot_argument(name), params), policy=(onnx, info),
                            what=f"playing {p}")
    if p.suffix != ".npz":
        raise GaitrefError(f"{p}: expected a reference or library .npz, a run folder or a policy.onnx")
    from gaitref.authoring import library, reference

    if library.is_library(p):
        lib, r = library.load_with_robot(p, robot)
        return StudioInputs(session=AuthorSession(r, robot_argument(robot or r.name)), library=lib,
                            what=f"library {p}")
    ref, r = reference.load_with_robot(p, robot)
    return StudioInputs(session=AuthorSession(r, robot_argument(robot or r.name), ref.gait), what=f"reference {p}")
