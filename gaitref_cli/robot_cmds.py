"""``gaitref robot init`` and ``gaitref robot check``: a first spec from a URDF, and is a spec ready?"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

robot_app = typer.Typer(help="Onboard a robot: check its spec and URDF.", no_args_is_help=True)


@robot_app.command("check")
def check(
    spec: Annotated[str, typer.Argument(metavar="SPEC", help="Robot spec .toml (or its folder), or mos / g1.")],
    reach: Annotated[bool, typer.Option(help="Also measure the reach envelope (about 10 s).")] = True,
    json_out: Annotated[Path | None, typer.Option("--json", help="Write the report to this JSON file.")] = None,
) -> None:
    """List every problem of a robot at once, what the MuJoCo import repaired, its reach, and whether it stands.

    Exit code 0 when the robot is READY (the verdict is the first line of stdout); 3 when it is NOT READY
    (the verdict and every problem on stderr, the rest of the report on stdout and in --json); 2 when the
    spec cannot be read at all.
    """
    from gaitref.atomic import check_writable, write_json_atomic
    from gaitref.errors import CheckFailed
    from gaitref.onboarding.check import check_robot
    from gaitref_cli.reference_cmds import print_summary

    if json_out is not None:
        check_writable(json_out)
    rep = check_robot(spec, reach=reach)
    if rep.ready:
        print(rep.verdict)
    for n in rep.notes:
        print(f"note: {n}")
    rows = {}
    if rep.joints:
        rows["joints, mass"] = f"{rep.joints} joints, {rep.mass_kg:.2f} kg"
        rows["standing height"] = f"{rep.standing_height_m:.3f} m (base, nominal posture)"
    if rep.gait_defaults:
        derived = set(rep.gait_from_geometry)
        rows["default gait"] = ", ".join(f"{k} {v:g}{' (geometry)' if k in derived else ''}"
                                         for k, v in rep.gait_defaults.items())
    units = {"body_height": "m", "vx": "m/s", "vy": "m/s", "wz": "rad/s"}
    for k, (lo, hi) in rep.ranges.items():
        rows[f"reachable {k}"] = "none" if lo != lo else f"[{lo:+.3f}, {hi:+.3f}] {units[k]}"
    if rep.standing is not None:
        s = rep.standing
        verdict = "stands" if s.stands else "FAILS"
        rows["standing test"] = (f"{verdict}: {s.seconds:.1f} s, base {s.base_height_start_m:.3f} -> "
                                 f"{s.base_height_end_m:.3f} m, feet slid {s.foot_slip_m * 1000:.0f} mm")
    if rows:
        print_summary(rep.robot, rows)
    if json_out is not None:
        write_json_atomic(json_out, rep.to_dict())
        print(f"wrote {json_out}")
    if not rep.ready:
        raise CheckFailed(rep.verdict, rep.problems)


def register(app: typer.Typer) -> None:
    app.add_typer(robot_app, name="robot")


@robot_app.command("init")
def init(
    urdf: Annotated[Path, typer.Argument(metavar="URDF", help="The robot's URDF.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Spec to write (.toml).")] = Path("robot.toml"),
    name: Annotated[str | None, typer.Option(help="Robot name. Default: from the URDF.")] = None,
    force: Annotated[bool, typer.Option(help="Overwrite --out if it exists.")] = False,
) -> None:
    """Write a first spec for URDF (legs, soles, nominal posture, gains, fall height), commented."""
    from gaitref.atomic import check_writable, write_text_atomic
    from gaitref.errors import GaitrefError
    from gaitref.onboarding.init import init_spec

    check_writable(out, (".toml",))
    if out.exists() and not force:
        raise GaitrefError(f"{out} exists: pass --force to overwrite it, or another --out")
    if not urdf.is_file():
        raise GaitrefError(f"{urdf}: no such file")
    text, notes = init_spec(urdf, name=name, spec_dir=out.resolve().parent)
    write_text_atomic(out, text)
    for n in notes:
        print(f"note: {n}")
    print(f"wrote {out}; next: gaitref robot check {out}")
