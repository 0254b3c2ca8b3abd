"""File output that never leaves a half-written file: check the target first, write a temporary, rename.

:func:`check_writable` validates an output path (and its suffix) before any work starts;
:func:`atomic_output` yields a temporary file in the target's folder and renames it into
place only when the body completed. An interrupted or failed write leaves neither a partial
file at the target nor a stray temporary, and the previous file at the target is unchanged.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import signal
import tempfile
import threading
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from gaitref.errors import OutputError

#: Figure formats gaitref writes (matplotlib back ends that need nothing extra).
FIGURE_SUFFIXES = (".png", ".pdf", ".svg")


def check_writable(path: str | Path, suffixes: Iterable[str] | None = None, *, what: str = "") -> Path:
    """Raise :class:`OutputError` unless ``path`` can be written: its folder exists, is a folder and is
    writable, ``path`` is not a folder, and (with ``suffixes``) its suffix is one of them."""
    path = Path(path)
    label = f"{what} {path}".strip()
    if suffixes is not None:
        allowed = tuple(suffixes)
        if path.suffix.lower() not in allowed:
            raise OutputError(f"cannot write {label}: unsupported file type {path.suffix or '(none)'!r} "
                              f"(use {', '.join(allowed)})")
    folder = path.parent if str(path.parent) else Path(".")
    if path.is_dir():
        raise OutputError(f"cannot write {label}: it is a folder")
    for parent in (folder, *folder.parents):
        if parent.exists():
            if not parent.is_dir():
                raise OutputError(f"cannot write {label}: {parent} is a file, not a folder")
            break
    if not folder.is_dir():
        raise OutputError(f"cannot write {label}: folder {folder} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputError(f"cannot write {label}: folder {folder} is not writable")
    return path


def check_creatable_folder(path: str | Path, *, what: str = "folder") -> Path:
    """Raise :class:`OutputError` unless folder ``path`` exists or can be created (its nearest existing
    ancestor is a writable folder)."""
    path = Path(path)
    for parent in (path, *path.parents):
        if parent.exists():
            if not parent.is_dir():
                raise OutputError(f"cannot create {what} {path}: {parent} is a file, not a folder")
            if not os.access(parent, os.W_OK | os.X_OK):
                raise OutputError(f"cannot create {what} {path}: {parent} is not writable")
            return path
    return path


@contextmanager
def new_folder(path: str | Path, *, holds_work: Callable[[Path], bool] = lambda _p: False) -> Iterator[Path]:
    """Yield folder ``path`` for a command to fill; if the body fails or is interrupted, leave the file system
    as it found it: a folder that did not exist is removed, one that was empty is emptied again, unless
    ``holds_work(path)`` says it now holds work worth keeping (a checkpoint). A folder that held files
    before is never touched. So a command refused half-way can simply be run again."""
    path = Path(path)
    existed = path.exists()
    was_empty = existed and path.is_dir() and not any(path.iterdir())
    try:
        yield path
    except BaseException:
        if (not existed or was_empty) and path.is_dir() and not holds_work(path):
            if existed:
                for child in list(path.iterdir()):
                    shutil.rmtree(child, ignore_errors=True) if child.is_dir() else child.unlink(missing_ok=True)
            else:
                shutil.rmtree(path, ignore_errors=True)
        raise


@contextmanager
def interrupts_held() -> Iterator[None]:
    """Hold SIGINT and SIGTERM back while the body runs; one that arrived meanwhile is handed to the handler
    that was in place (Ctrl-C's KeyboardInterrupt, gaitref's own, or the default) as the body ends. For a step
    an interrupt must not cut in half, such as a constructor that starts a thread writing into a folder that
    :func:`new_folder` removes on an interrupt (the thread would outlive its folder). The Python-level handlers
    are swapped, not the signal mask: a process with other threads (torch's) takes a signal on any of them.
    Outside the main thread (where Python delivers no signals) it holds nothing."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    held: list[int] = []
    previous = {s: signal.signal(s, lambda signum, _frame: held.append(signum))
                for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        if held:
            handler = previous[held[0]]
            if callable(handler):
                handler(held[0], None)
            elif handler == signal.SIG_DFL:
                signal.raise_signal(held[0])


@contextmanager
def atomic_output(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path (same folder and suffix as ``path``); on success rename it to ``path``.

    Errors of the file system (no space, permission, a read-only or virtual file system) are
    raised as :class:`OutputError` naming ``path``, never the temporary.
    """
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix or ".tmp", dir=folder)
        os.close(fd)
    except OSError as e:
        raise OutputError(f"cannot write {path}: {e.strerror or e}") from e
    try:
        yield Path(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except OSError as e:
        Path(tmp).unlink(missing_ok=True)
        raise OutputError(f"cannot write {path}: {e.strerror or e}") from e
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_text_atomic(path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically."""
    with atomic_output(path) as tmp:
        tmp.write_text(text)
    return Path(path)


def json_text(obj: Any, indent: int | None = 2) -> str:
    """``obj`` as strict JSON text: NaN and infinities (a figure that could not be measured) become ``null``,
    which every JSON reader accepts (``json.dumps`` alone writes ``NaN``, which is not JSON)."""

    def clean(v: Any) -> Any:
        if isinstance(v, float):
            return v if math.isfinite(v) else None
        if isinstance(v, dict):
            return {k: clean(x) for k, x in v.items()}
        if isinstance(v, list | tuple):
            return [clean(x) for x in v]
        return v

    return json.dumps(clean(obj), indent=indent, allow_nan=False)


def write_json_atomic(path: str | Path, obj: Any) -> Path:
    """Write ``obj`` to ``path`` atomically as strict JSON (:func:`json_text`)."""
    return write_text_atomic(path, json_text(obj))


def write_bytes_atomic(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically, flushed to disk before the rename."""
    with atomic_output(path) as tmp, tmp.open("wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    return Path(path)
