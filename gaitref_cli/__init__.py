"""The ``gaitref`` command line: a thin Typer layer over the :mod:`gaitref` library."""
