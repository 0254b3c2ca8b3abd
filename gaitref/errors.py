"""The gaitref exception hierarchy.

Every error the library raises on bad input derives from :class:`GaitrefError`; the CLI
turns it into a one-line message and exit code 2. Errors keep their evidence as attributes.
"""

from __future__ import annotations

from pathlib import Path


class GaitrefError(Exception):
    """Base class of all expected gaitref errors (bad input, unreachable targets, bad files)."""


class CheckFailed(GaitrefError):
    """A check ran to its end and its verdict is a failure (``robot check``: the robot is not ready).

    Not bad input: the CLI prints ``verdict`` and each of ``problems`` on stderr and exits with
    :data:`EXIT_CHECK_FAILED`, so that a script can gate on the check and still tell a failed
    check (3) from input it could not read (2).

    Attributes:
        verdict: the one-line verdict (e.g. ``"NOT READY: 2 problem(s) above"``).
        problems: one line per problem found, in the order found.
    """

    def __init__(self, verdict: str, problems: list[str] | tuple[str, ...] = ()) -> None:
        super().__init__(verdict)
        self.verdict = verdict
        self.problems = list(problems)


#: Exit code of a check that ran and did not pass (:class:`CheckFailed`).
EXIT_CHECK_FAILED = 3


class RobotSpecError(GaitrefError):
    """A robot name, URDF or spec file is unknown, unreadable or inconsistent."""


class GaitParamError(GaitrefError, ValueError):
    """A gait parameter is out of its valid range."""


class ReferenceFileError(GaitrefError):
    """A reference file is missing, corrupt, of an unknown version or for another robot."""


class IKError(GaitrefError):
    """Inverse kinematics could not realise a keyframed target.

    Attributes:
        frame: index of the first frame that failed.
        time: its time [s].
        residual: the remaining task error at that frame ([m] and [rad], max-norm).
        reachable: human-readable reachable parameter ranges, when they were computed.
        limits: the joints of the failing leg at a limit, as (joint, "lower" or "upper", limit [rad]).
    """

    def __init__(self, message: str, *, frame: int, time: float, residual: float,
                 limits: tuple[tuple[str, str, float], ...] = ()) -> None:
        super().__init__(message)
        self.frame = frame
        self.limits = limits
        self.time = time
        self.residual = residual
        self.reachable: str = ""

    def __str__(self) -> str:
        base = super().__str__()
        return f"{base}; {self.reachable}" if self.reachable else base


class SimulationError(GaitrefError):
    """The physics diverged or a simulation set-up is invalid."""


class OutputError(GaitrefError):
    """An output file cannot be written (folder missing, not writable, unsupported type, disk full)."""


class ConfigError(GaitrefError, ValueError):
    """A training or command-line setting is out of its valid range or of the wrong type."""


class TrainingError(GaitrefError):
    """Training cannot go on (NaN, bad run folder, ...)."""


class Interrupted(GaitrefError):
    """Training stopped by Ctrl-C or SIGTERM; ``checkpoint`` is the newest checkpoint (None if nothing was saved)."""

    interrupted = True

    def __init__(self, message: str, checkpoint: Path | None) -> None:
        super().__init__(message)
        self.checkpoint = checkpoint


class PlayerError(GaitrefError):
    """A policy folder, ``policy.json``, ``policy.onnx`` or command schedule that cannot be played."""
