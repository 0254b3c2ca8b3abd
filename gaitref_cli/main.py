"""Entry point of the ``gaitref`` command: the Typer app and the one place errors become messages.

Library errors (:class:`gaitref.errors.GaitrefError`) and bad command-line values print one
line on stderr and exit with code 2; Ctrl-C exits with 130. Heavy modules (MuJoCo, torch,
matplotlib) are imported only inside the commands that need them.
"""

from __future__ import annotations

import sys

import click
import typer

from gaitref.errors import GaitrefError
from gaitref_cli import check_cmd, reference_cmds, train_cmds

app = typer.Typer(
    name="gaitref",
    help="Casual gait references and AdaMimic training for legged robots.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)
reference_cmds.register(app)
check_cmd.register(app)
train_cmds.register(app)


def error(message: str) -> None:
    """Print a one-line error on stderr and exit with code 2."""
    print(f"gaitref: error: {message}", file=sys.stderr)
    raise SystemExit(2)


def main(argv: list[str] | None = None) -> None:
    """Run the CLI; never shows a traceback for expected errors."""
    try:
        app(args=argv, standalone_mode=False)
    except click.exceptions.NoArgsIsHelpError as e:  # `gaitref` alone: the help text, exit 0
        print(e.ctx.get_help() if e.ctx else "", file=sys.stdout)
    except click.exceptions.UsageError as e:
        error(" ".join(e.format_message().split()))
    except click.exceptions.Abort:
        print("gaitref: interrupted", file=sys.stderr)
        raise SystemExit(130) from None
    except click.exceptions.Exit as e:
        raise SystemExit(e.exit_code) from None
    except GaitrefError as e:
        error(" ".join(str(e).split()))
    except KeyboardInterrupt:
        print("gaitref: interrupted", file=sys.stderr)
        raise SystemExit(130) from None
    except OSError as e:
        error(f"{e.strerror or e}: {e.filename}" if getattr(e, "filename", None) else str(e))


if __name__ == "__main__":
    main()
