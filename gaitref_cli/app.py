"""The ``gaitref`` Typer app: its commands, registered from one module per command group."""

from __future__ import annotations

import typer

from gaitref_cli import check_cmd, play_cmd, reference_cmds, robot_cmds, sweep_cmds, train_cmds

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
play_cmd.register(app)
robot_cmds.register(app)
sweep_cmds.register(app)
