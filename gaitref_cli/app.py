"""The ``gaitref`` Typer app: its commands, registered from one module per command group."""

from __future__ import annotations

from typing import Annotated

import typer

from gaitref._version import __version__
from gaitref_cli import check_cmd, play_cmd, reference_cmds, robot_cmds, studio_cmd, sweep_cmds, train_cmds

app = typer.Typer(
    name="gaitref",
    help="Casual gait references and AdaMimic training for legged robots (AdaMimic: Zhang et al., L4DC 2022).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


def _print_version(value: bool) -> None:
    if value:
        print(f"gaitref {__version__}")
        raise typer.Exit()


@app.callback()
def _options(
    version: Annotated[bool, typer.Option("--version", callback=_print_version, is_eager=True,
                                          help="Print gaitref's version and exit.")] = False,
) -> None:
    """Casual gait references and AdaMimic training for legged robots (AdaMimic: Zhang et al., L4DC 2022)."""


reference_cmds.register(app)
check_cmd.register(app)
train_cmds.register(app)
play_cmd.register(app)
robot_cmds.register(app)
sweep_cmds.register(app)
studio_cmd.register(app)
