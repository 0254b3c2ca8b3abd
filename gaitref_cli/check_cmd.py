"""``gaitref check``: open-loop physics playback of a reference (see :mod:`gaitref.playback`)."""

from __future__ import annotations

import typer


def register(app: typer.Typer) -> None:
    return None
