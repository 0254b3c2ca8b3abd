"""Command schedules for ``gaitref play`` and ``gaitref eval``: segments of a held command (TOML
``[[segment]]`` tables with ``seconds`` and ``command = [vx, vy, wz]``)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from gaitref.errors import PlayerError
from gaitref.validate import is_number, read_toml

#: Longest play [s] and most schedule segments.
MAX_PLAY_S = 3600.0


MAX_SEGMENTS = 1000


# -- command schedules -------------------------------------------------------------------------
@dataclass(frozen=True)
class Segment:
    """Hold ``command`` (vx [m/s], vy [m/s], wz [rad/s]) for ``seconds``."""

    seconds: float
    command: tuple[float, float, float]


def make_segment(seconds: Any, command: Any, where: str) -> Segment:
    """A checked :class:`Segment` (``where`` names the source in errors)."""
    if not is_number(seconds) or not 0 < seconds <= MAX_PLAY_S:
        raise PlayerError(f"{where}: seconds must be a number in (0, {MAX_PLAY_S:g}] (got {seconds!r})")
    if (not isinstance(command, list | tuple) or len(command) != 3
            or not all(is_number(c) and abs(c) <= 10 for c in command)):
        raise PlayerError(f"{where}: command must be three numbers vx, vy, wz with |value| <= 10 (got {command!r})")
    return Segment(float(seconds), tuple(float(c) for c in command))


def parse_command(text: str) -> tuple[float, float, float]:
    """``"vx,vy,wz"`` -> a command; a :class:`PlayerError` otherwise."""
    try:
        parts = [float(p) for p in text.split(",")]
    except ValueError:
        raise PlayerError(f"--command must be three numbers vx,vy,wz (got {text!r})") from None
    return make_segment(1.0, parts, "--command").command


def read_schedule(path: str | Path) -> list[Segment]:
    """A TOML schedule: ``[[segment]]`` tables with ``seconds`` and ``command = [vx, vy, wz]``."""
    path = Path(path)
    doc = read_toml(path, PlayerError, "schedule")
    unknown = set(doc) - {"segment"}
    segs = doc.get("segment")
    if unknown or not isinstance(segs, list) or not segs or len(segs) > MAX_SEGMENTS:
        raise PlayerError(f"{path}: a schedule is 1 to {MAX_SEGMENTS} [[segment]] tables (seconds, command)"
                          + (f"; unknown keys {sorted(unknown)}" if unknown else ""))
    out = []
    for i, s in enumerate(segs):
        where = f"{path} segment {i + 1}"
        if not isinstance(s, dict) or set(s) - {"seconds", "command"}:
            raise PlayerError(f"{where}: only seconds and command are allowed")
        out.append(make_segment(s.get("seconds"), s.get("command"), where))
    if sum(s.seconds for s in out) > MAX_PLAY_S:
        raise PlayerError(f"{path}: the schedule is longer than {MAX_PLAY_S:g} s")
    return out
