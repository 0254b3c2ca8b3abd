"""Entry point of the ``gaitref`` command: the one place errors become messages and exit codes.

Exit codes (``docs/reliability.md``): 0 success; 2 bad input or an expected failure
(:class:`gaitref.errors.GaitrefError`, a bad command-line value, a file that cannot be read or
written), with one line on stderr; 130 interrupted (Ctrl-C or SIGTERM), with one line on
stderr; 1 an internal error (a bug), with one line on stderr (``GAITREF_DEBUG=1`` shows the
traceback). This module imports only the standard library at the top, so that an interrupt
during the start-up imports is handled like any other; heavy modules (MuJoCo, torch,
matplotlib) are imported only inside the commands that need them.
"""

from __future__ import annotations

import os
import signal
import sys

EXIT_ERROR, EXIT_BUG, EXIT_INTERRUPTED = 2, 1, 130


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def error(message: str, code: int = EXIT_ERROR) -> None:
    """Print a one-line error on stderr and exit with ``code`` (2 by default)."""
    print(f"gaitref: error: {_one_line(message)}", file=sys.stderr)
    raise SystemExit(code)


#: True while :func:`main` runs the command line (not an embedding caller): signals are then ours to set.
_COMMAND_LINE = False


def _interrupted(message: str = "interrupted") -> None:
    if _COMMAND_LINE:  # the outcome is decided: a second Ctrl-C (or one still pending) must not turn exit 130
        _ignore_interrupts()  # into a death by SIGINT on the way out
    print(f"gaitref: {_one_line(message)}", file=sys.stderr)
    raise SystemExit(EXIT_INTERRUPTED)


def _on_sigterm(signum: int, frame: object) -> None:
    raise KeyboardInterrupt  # the same clean path as Ctrl-C: checkpoints, no partial files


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
    global _COMMAND_LINE
    _COMMAND_LINE = argv is None
    try:
        signal.signal(signal.SIGTERM, _on_sigterm)
    except ValueError:  # not the main thread (embedded use): leave signals alone
        pass
    try:
        _run(argv)
    except KeyboardInterrupt:  # also during the imports, before _run's handlers exist
        _interrupted()
    finally:
        if argv is None:  # the command line (not an embedding caller): the outcome is decided, so an
            _ignore_interrupts()  # interrupt during interpreter shutdown must not turn it into a -SIGINT death


def _ignore_interrupts() -> None:
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
    except ValueError:  # not the main thread
        pass


def _run(argv: list[str] | None) -> None:
    import click

    from gaitref.errors import GaitrefError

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
