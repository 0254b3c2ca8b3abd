"""``gaitref sweep run|status|report``: grids of training runs (rl.sweeps.sweep) and their report (rl.sweeps.report)."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer

sweep_app = typer.Typer(help="Grids of training runs (e.g. the paper's, examples/paper_grid.toml) and their report.",
                        no_args_is_help=True)


@sweep_app.command("run")
def run(
    spec: Annotated[Path, typer.Argument(metavar="SPEC", help="Sweep file (.toml), e.g. examples/paper_grid.toml.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Sweep folder; run the same command again to resume it.")],
    only: Annotated[
        str | None, typer.Option(help="Run only the runs whose name matches this glob, e.g. '1.1_*' (runs are "
                                      "named <task>_<weighting>_s<seed>; see `gaitref sweep status`).")
    ] = None,
    ray: Annotated[
        str | None, typer.Option(help="Distribute the runs with Ray (pip install 'gaitref[sweep]'): 'local' (a Ray "
                                      "instance on this machine), 'auto' or host:port (a cluster; the sweep folder "
                                      "must be on a filesystem every node sees).")
    ] = None,
) -> None:
    """Train every run of a sweep (one after another here, or on Ray), each into SWEEP/runs/<name>/, and
    evaluate each final policy; finished runs are skipped, an interrupted one resumes."""
    from rl.sweeps.sweep import read_sweep, run_sweep

    s = read_sweep(spec)
    print(f"sweep {spec}: {len(s.runs)} runs of {s.samples} samples each ({s.preset} preset) into {out}", flush=True)

    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    progress = Progress(TextColumn("{task.description}"), BarColumn(), TextColumn("{task.completed}/{task.total}"),
                        TextColumn("{task.fields[info]}"), TimeElapsedColumn(), disable=not sys.stderr.isatty())
    bar = progress.add_task("run", total=1, info="")
    quiet = progress.disable

    def on_iteration(row: dict, done: int, total: int) -> None:
        walk = ""
        if row.get("walks", "") != "":
            walk = f"; eval vx {row['eval_vx']:+.2f} m/s, falls {row['eval_falls']}{', WALKS' if row['walks'] else ''}"
        info = f"Performance {row['performance']:.3f}, Imitation {row['imitation']:.3f}{walk}"
        progress.update(bar, completed=done, total=total, info=info)
        if quiet and (done == 1 or done % 20 == 0 or done == total or row.get("walks", "") != ""):
            print(f"  it {int(row['iteration'])} ({done}/{total}, {row['wall_s']:.0f} s, {int(row['samples'])} "
                  f"samples): {info}", flush=True)

    def notify(text: str) -> None:
        if text.startswith("[") and "]" in text:  # "[i/n] name: state": a new run
            progress.update(bar, description=text.split(":")[0], completed=0, info="")
        if quiet:
            print(f"gaitref: {text}", flush=True)
        else:
            progress.console.print(f"gaitref: {text}")

    from gaitref.errors import Interrupted

    try:
        with progress:
            results = run_sweep(s, out, only=only, ray=ray, on_iteration=on_iteration if ray is None else None,
                                notify=notify)
    except Interrupted as e:
        saved = f"the interrupted run is saved in {e.checkpoint.parent.parent}; " if e.checkpoint else ""
        raise Interrupted(f"interrupted; {saved}run `gaitref sweep run {spec} --out {out}` again to resume the sweep "
                          "(finished runs are skipped)", e.checkpoint) from None
    walked = sum(r["final_eval"]["walks"] for r in results)
    print(f"{len(results)} runs finished in {out}; {walked} walk at the end. "
          f"Next: gaitref sweep report {out} --out <folder>")


@sweep_app.command("status")
def status(sweep: Annotated[Path, typer.Argument(metavar="SWEEP", help="Sweep folder.")]) -> None:
    """List the runs of a sweep folder and their state (done, trained, partial, new)."""
    from rl.sweeps.sweep import SweepError, read_sweep
    from rl.sweeps.sweep import status as run_status

    if not (sweep / "sweep.toml").is_file():
        raise SweepError(f"{sweep} is not a sweep folder (no sweep.toml)")
    rows = run_status(read_sweep(sweep / "sweep.toml"), sweep)
    width = max(len(n) for n, _ in rows)
    for name, state in rows:
        print(f"{name:<{width}}  {state}")
    done = sum(s == "done" for _, s in rows)
    print(f"{done} of {len(rows)} runs done", file=sys.stderr)


@sweep_app.command("report")
def report(
    sweep: Annotated[Path, typer.Argument(metavar="SWEEP", help="Sweep folder.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Folder for the report (reproduction.md) and figures.")],
    filmstrips: Annotated[bool, typer.Option(help="Render filmstrips of the gaits (needs offscreen OpenGL).")] = True,
) -> None:
    """Write the table (Markdown), learning curves and filmstrips of a sweep, from its run folders alone."""
    import os

    if filmstrips:
        os.environ.setdefault("MUJOCO_GL", "egl")
    from rl.sweeps.report import write_report

    for path in write_report(sweep, out, filmstrips=filmstrips):
        print(f"wrote {path}")


def register(app: typer.Typer) -> None:
    app.add_typer(sweep_app, name="sweep")
