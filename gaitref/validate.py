"""Checks of plain values read from files and command lines: type, finiteness and range.

Each function returns a problem as text (``None`` when the value is fine), so a caller can
collect every problem of a file before raising one error that lists them all.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any


def is_number(value: Any) -> bool:
    """True for an int or float that is not a bool."""
    return isinstance(value, int | float) and not isinstance(value, bool)


def number_problem(name: str, value: Any, lo: float | None = None, hi: float | None = None, *,
                   integer: bool = False, lo_open: bool = False, why: str = "") -> str | None:
    """Why ``value`` is not a finite number (an integer with ``integer``) in [lo, hi] (lo excluded with ``lo_open``)."""
    kind = "a whole number" if integer else "a finite number"
    if not is_number(value) or (integer and (not isinstance(value, int) and not float(value).is_integer())):
        return f"{name} must be {kind} (got {value!r})"
    if not math.isfinite(value):
        return f"{name} must be {kind} (got {value!r})"
    reason = f" ({why})" if why else ""
    if lo is not None and (value <= lo if lo_open else value < lo):
        return f"{name} must be {'>' if lo_open else '>='} {lo:g}{reason} (got {value!r})"
    if hi is not None and value > hi:
        return f"{name} must be <= {hi:g}{reason} (got {value!r})"
    return None


def string_list_problem(name: str, value: Any, *, non_empty: bool = True, unique: bool = True) -> str | None:
    """Why ``value`` is not a list of strings (non-empty, without repeats)."""
    if not isinstance(value, list | tuple) or not all(isinstance(v, str) for v in value):
        return f"{name} must be a list of strings (got {value!r})"
    if non_empty and not value:
        return f"{name} must not be empty"
    if unique and len(set(value)) != len(value):
        return f"{name} lists a name twice"
    return None


def unknown_keys_problem(where: str, table: dict[str, Any], valid: set[str] | frozenset[str]) -> str | None:
    """Why ``table`` has keys outside ``valid``."""
    unknown = set(table) - set(valid)
    if unknown:
        return f"{where}: unknown keys {sorted(unknown)} (valid: {sorted(valid)})"
    return None


def read_file_bytes(path: str | Path, error: type[Exception], what: str = "", kind: str = "file") -> bytes:
    """The bytes of the file at ``path``; raises ``error`` with one line naming it (``what``, e.g. ``"robot
    spec"``) when it is missing, a folder (not a ``kind``, e.g. ``".toml file"``) or unreadable."""
    path = Path(path)
    name = f"{what} {path}" if what else str(path)
    try:
        return path.read_bytes()
    except FileNotFoundError:
        raise error(f"{name} does not exist") from None
    except IsADirectoryError:
        raise error(f"{name} is a folder, not a {kind}") from None
    except OSError as e:
        raise error(f"cannot read {name}: {e.strerror or e}") from None


def read_text_file(path: str | Path, error: type[Exception], what: str = "", kind: str = "file") -> str:
    """The UTF-8 text of the file at ``path`` (:func:`read_file_bytes`); a binary file is ``error`` too."""
    data = read_file_bytes(path, error, what, kind)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        name = f"{what} {path}" if what else str(path)
        raise error(f"{name} is not a text file: {e}") from None


def read_toml(path: str | Path, error: type[Exception], what: str = "") -> dict[str, Any]:
    """The TOML document in ``path``; raises ``error`` with one line if it cannot be read or parsed.

    ``what`` names the file in the message (e.g. ``"robot spec"``).
    """
    name = f"{what} {path}" if what else str(path)
    data = read_file_bytes(path, error, what, ".toml file")
    try:
        return tomllib.loads(data.decode("utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise error(f"{name} is not valid TOML: {e}") from None
