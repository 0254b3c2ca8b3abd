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
    vx: Annotated[float | None, typer.Option(help="Commanded forward velocity [m/s]. Default 0.")] = None,
    vy: Annotated[float | None, typer.Option(help="Commanded lateral (leftward) velocity [m/s]. Default 0.")] = None,
    wz: Annotated[float | None, typer.Option(help="Commanded yaw rate [rad/s], positive to the left. Default 0.")
                  ] = None,
    grid: Annotated[
        str | None, typer.Option(help="Make a gait library instead: the steady cycle at every point of a command "
                                      "grid, e.g. 'vx=-0.4:0.6:0.1,vy=-0.2:0.2:0.1,wz=-1:1:0.25' (start:stop:step "
                                      "or one value per axis; axes left out are 0), built on all cores.")
    ] = None,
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
    """Make a casual gait reference: keyframes, quintic Bezier splines, Pinocchio IK (or a library with --grid)."""
    from gaitref.atomic import check_writable
    from gaitref.authoring import reference
    from gaitref.authoring.gait import GaitParams
    from gaitref.errors import GaitrefError
    from gaitref.robot import load_robot

    check_writable(out, (".npz",))
    if grid is not None:
        if any(v is not None for v in (vx, vy, wz)):
            raise GaitrefError("--grid gives the commands: leave out --vx, --vy and --wz")
        from gaitref.authoring import library

        axes = library.parse_grid(grid)
        r = load_robot(robot)
        shape = {k: v for k, v in {"step_period": period, "double_support": double_support,
                                   "swing_height": swing_height, "body_height": body_height,
                                   "foot_spacing": foot_spacing}.items() if v is not None}
        lib = library.build_library(r, axes, gait=shape)
        library.save(lib, out)
        print_summary(f"wrote {out}", lib.summary())
        missed = lib.meta["unreachable"]
        for u in missed[:10]:
            print(f"  unreachable ({', '.join(f'{c:+g}' for c in u['command'])}): {u['why']}")
        if len(missed) > 10:
            print(f"  ... and {len(missed) - 10} more unreachable points (gaitref info {out} lists them all)")
        return
    vx, vy, wz = vx or 0.0, vy or 0.0, wz or 0.0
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


def info(path: Annotated[Path, typer.Argument(help="Reference or gait library file (.npz).")]) -> None:
    """Print the summary of an existing reference or gait library file (validates it first)."""
    from gaitref.authoring import library, reference

    if library.is_library(path):
        lib = library.load(path)
        print_summary(str(path), lib.summary())
        for u in lib.meta["unreachable"]:
            print(f"  unreachable ({', '.join(f'{c:+g}' for c in u['command'])}): {u['why']}")
        return
    ref = reference.load(path)
    print_summary(str(path), ref.summary())


def plot(
    path: Annotated[Path, typer.Argument(help="Reference or gait library file (.npz).")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Figure to write (.png, .pdf or .svg).")],
) -> None:
    """Plot a reference (body and feet in the sagittal x-z plane with their critical frames, and joint angles),
    or a gait library (its reachable grid points, one panel per yaw rate)."""
    from gaitref import plotting
    from gaitref.atomic import FIGURE_SUFFIXES, check_writable
    from gaitref.authoring import reference

    check_writable(out, FIGURE_SUFFIXES)
    from gaitref.authoring import library

    if library.is_library(path):
        plotting.plot_library(library.load(path), out)
        print(f"wrote {out}")
        return
    ref = reference.load(path)
    plotting.plot_reference(ref, out)
    print(f"wrote {out}")


def register(app: typer.Typer) -> None:
    app.command()(make)
    app.command()(info)
    app.command()(plot)
