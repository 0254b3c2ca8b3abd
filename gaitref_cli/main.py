"""Entry point of the ``gaitref`` command: the one place errors become messages and exit codes.

Exit codes (``docs/reliability.md``): 0 success; 2 bad input or an expected failure
(:class:`gaitref.errors.GaitrefError`, a bad command-line value, a file that cannot be read or
written), with one line on stderr; 3 a check that ran and did not pass
(:class:`gaitref.errors.CheckFailed`: ``robot check`` NOT READY), its verdict and problems on
stderr; 130 interrupted (Ctrl-C or SIGTERM), with one line on stderr; 1 an internal error (a bug),
with one line on stderr (``GAITREF_DEBUG=1`` shows the traceback). This module imports only the
standard library at the top, so that an interrupt during the start-up imports is handled like any
other; heavy modules (MuJoCo, torch, matplotlib) are imported only inside the commands that need them.
"""

from __future__ import annotations

import atexit
import os
import signal
import sys

EXIT_ERROR, EXIT_BUG, EXIT_INTERRUPTED = 2, 1, 130


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def error(message: str, code: int = EXIT_ERROR) -> None:
    """Print a one-line error on stderr and exit with ``code`` (2 by default).

    After a Ctrl-C or SIGTERM the error is the interrupt's doing (an import cut short by it fails
    later as an ``ImportError``, say), so it is reported as the interrupt: exit 130."""
    if _SIGNALLED:
        _interrupted()
    print(f"gaitref: error: {_one_line(message)}", file=sys.stderr)
    raise SystemExit(code)


#: True while :func:`main` runs the command line (not an embedding caller): signals are then ours to set.
_COMMAND_LINE = False
#: True once a SIGINT or SIGTERM reached :func:`main`'s handlers.
_SIGNALLED = False


def _interrupted(message: str = "interrupted") -> None:
    if _COMMAND_LINE:  # the outcome is decided: a second Ctrl-C (or one still pending) must not turn exit 130
        _ignore_interrupts()  # into a death by SIGINT on the way out
    print(f"gaitref: {_one_line(message)}", file=sys.stderr)
    raise SystemExit(EXIT_INTERRUPTED)


def _on_signal(signum: int, frame: object) -> None:
    """SIGINT and SIGTERM: remembered, then the same clean path as Ctrl-C (checkpoints, no partial files)."""
    global _SIGNALLED
    _SIGNALLED = True
    raise KeyboardInterrupt


def _invoke(argv: list[str] | None) -> None:
    """Parse and run a command with click directly, so that exceptions reach :func:`main` unchanged
    (typer's own runner turns Ctrl-C into a silent return value)."""
    import typer

    from gaitref_cli.app import app

    command = typer.main.get_command(app)
    args = list(sys.argv[1:] if argv is None else argv)
    with command.make_context("gaitref", args) as ctx:
        command.invoke(ctx)


def main(argv: list[str] | None = None) -> None:
    """Run the CLI; never shows a traceback for expected errors."""
    global _COMMAND_LINE, _SIGNALLED
    _COMMAND_LINE, _SIGNALLED = argv is None, False
    try:
        signal.signal(signal.SIGTERM, _on_signal)
        if _COMMAND_LINE:
            signal.signal(signal.SIGINT, _on_signal)
    except ValueError:  # not the main thread (embedded use): leave signals alone
        pass
    try:
        try:
            _run(argv)
        except KeyboardInterrupt:  # also during the imports, before _run's handlers exist
            _interrupted()
    except SystemExit as e:
        if _COMMAND_LINE and _SIGNALLED:
            _exit_decided(e.code)
        raise
    finally:
        if _COMMAND_LINE:  # the outcome is decided, so an interrupt during interpreter
            _ignore_interrupts()  # shutdown must not turn it into a -SIGINT death
    if _COMMAND_LINE and _SIGNALLED:
        _exit_decided(0)


def _exit_decided(code: object) -> None:
    """Exit with ``code`` now that a signal was received, after the ``atexit`` handlers.

    CPython kills itself with SIGINT on the way out when a KeyboardInterrupt ever escaped a nested
    ``PyRun_String`` (MuJoCo's and Boost.Python's bindings run such code while they import), even
    after gaitref handled the interrupt: the exit code would be lost. So this skips the
    interpreter's finalisation, which holds nothing of ours: files are written atomically and their
    temporaries removed while the exception unwinds."""
    _ignore_interrupts()
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed pipe: nothing more can be said
            pass
    os._exit(code if isinstance(code, int) else 0 if code is None else EXIT_BUG)


def _ignore_interrupts() -> None:
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
    except ValueError:  # not the main thread
        pass


def _run(argv: list[str] | None) -> None:
    import click

    from gaitref.errors import EXIT_CHECK_FAILED, CheckFailed, GaitrefError

    try:
        _invoke(argv)
    except click.exceptions.NoArgsIsHelpError as e:  # `gaitref` alone: the help text, exit 0
        print(e.ctx.get_help() if e.ctx else "", file=sys.stdout)
    except click.exceptions.UsageError as e:
        error(e.format_message())
    except click.exceptions.Abort:
        _interrupted()
    except click.exceptions.Exit as e:
        raise SystemExit(e.exit_code) from None
    except CheckFailed as e:  # the check ran; its verdict is a failure: the verdict and its problems, exit 3
        if _SIGNALLED:
            _interrupted()
        for line in (e.verdict, *(f"problem: {p}" for p in e.problems)):
            print(f"gaitref: {_one_line(line)}", file=sys.stderr)
        raise SystemExit(EXIT_CHECK_FAILED) from None
    except GaitrefError as e:
        if getattr(e, "interrupted", False):
            _interrupted(str(e))
        error(str(e))
    except KeyboardInterrupt:
        _interrupted()
    except MemoryError:
        error("out of memory (the request is larger than this machine can hold)")
    except OSError as e:
        error(f"{e.strerror or e}: {e.filename}" if getattr(e, "filename", None) else str(e))
    except Exception as e:  # noqa: BLE001 - the last line of defence: a bug, reported in one line
        if os.environ.get("GAITREF_DEBUG"):
            raise
        error(f"internal error ({e.__class__.__name__}: {e}); please report it (GAITREF_DEBUG=1 shows the "
              "traceback)", EXIT_BUG)


if __name__ == "__main__":
    main()
