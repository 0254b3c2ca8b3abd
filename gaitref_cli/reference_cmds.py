"""``gaitref make``, ``gaitref info`` and ``gaitref plot``: author and inspect references."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

RobotOpt = Annotated[
    str, typer.Option("--robot", help="Built-in robot (mos, g1) or path to a robot spec .toml (or its folder).")
]


def print_summary(title: str, rows: dict[str, str]) -> None:
    """Print a two-column table of figures (plain text: `make` must start fast, rich costs 25 ms)."""
    width = max(len(k) for k in rows)
    print(title)
    for k, v in rows.items():
        print(f"  {k:<{width}}  {v}")


def make(
    out: Annotated[Path, typer.Option("--out", "-o", help="Reference file to write (.npz); written atomically.")],
    vx: Annotated[float, typer.Option(help="Commanded forward velocity [m/s].")] = 0.0,
    vy: Annotated[float, typer.Option(help="Commanded lateral (leftward) velocity [m/s].")] = 0.0,
    wz: Annotated[float, typer.Option(help="Commanded yaw rate [rad/s], positive to the left.")] = 0.0,
    robot: RobotOpt = "mos",
    period: Annotated[
        float | None, typer.Option(help="Step period [s] (a cycle is two steps). Default: robot's.")
    ] = None,
    double_support: Annotated[
        float | None, typer.Option(help="Fraction of a step with both feet down, 0 to 0.8. Default: robot's.")
    ] = None,
    swing_height: Annotated[float | None, typer.Option(help="Swing-foot apex height [m]. Default: robot's.")] = None,
    body_height: Annotated[float | None, typer.Option(help="Fixed base height [m]. Default: robot's.")] = None,
    foot_spacing: Annotated[float | None, typer.Option(help="Lateral sole spacing [m]. Default: robot's.")] = None,
    cycles: Annotated[int, typer.Option(help="Gait cycles (two steps each); the first step is a half step.")] = 10,
) -> None:
    """Make a casual gait reference: keyframes, quintic Bezier splines, Pinocchio IK."""
    from gaitref import reference
    from gaitref.atomic import check_writable
    from gaitref.gait import GaitParams
    from gaitref.robot import load_robot

    check_writable(out, (".npz",))
    r = load_robot(robot)
    params = GaitParams.for_robot(
        r.spec.gait_defaults, vx=vx, vy=vy, wz=wz, step_period=period, double_support=double_support,
        swing_height=swing_height, body_height=body_height, foot_spacing=foot_spacing, cycles=cycles,
    )
    given = {"step_period": period, "double_support": double_support, "swing_height": swing_height,
             "body_height": body_height, "foot_spacing": foot_spacing}
    derived = {k: v for k, v in r.gait_from_geometry.items() if given.get(k) is None}
    if derived:
        import sys

        print(f"gaitref: note: {r.spec.spec_path.name} has no [gait] {', '.join(derived)}; from the robot's "
              "geometry (leg length, standing height, sole spacing): "
              + ", ".join(f"{k} = {v:g}" for k, v in derived.items()), file=sys.stderr)
    ref = reference.make_reference(r, params)
    reference.save(ref, out)
    print_summary(f"wrote {out}", ref.summary())


def info(path: Annotated[Path, typer.Argument(help="Reference file (.npz).")]) -> None:
    """Print the summary of an existing reference file (validates it first)."""
    from gaitref import reference

    ref = reference.load(path)
    print_summary(str(path), ref.summary())


def plot(
    path: Annotated[Path, typer.Argument(help="Reference file (.npz).")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Figure to write (.png, .pdf or .svg).")],
) -> None:
    """Plot a reference: body and feet in the sagittal x-z plane with their critical frames, and joint angles."""
    from gaitref import plotting, reference
    from gaitref.atomic import FIGURE_SUFFIXES, check_writable

    check_writable(out, FIGURE_SUFFIXES)
    ref = reference.load(path)
    plotting.plot_reference(ref, out)
    print(f"wrote {out}")


def register(app: typer.Typer) -> None:
    app.command()(make)
    app.command()(info)
    app.command()(plot)
