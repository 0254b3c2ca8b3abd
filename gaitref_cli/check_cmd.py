"""``gaitref check``: open-loop physics playback of a reference (see :mod:`gaitref.simulation.playback`)."""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Annotated

import typer


def _fmt_run(r) -> dict[str, str]:
    sat = ", ".join(f"{k} {v * 100:.0f} %" for k, v in list(r.saturated_joints.items())[:4]) or "none"
    return {
        "steps (physics touch-downs)": str(r.steps),
        "distance / intended": f"{r.distance_m:.3f} m / {r.intended_distance_m:.3f} m",
        "heading drift": f"{math.degrees(r.heading_drift_rad):+.1f} deg",
        "tracking error peak / mean": f"{r.tracking_error_peak_rad:.3f} / {r.tracking_error_mean_rad:.3f} rad",
        "at the torque-speed envelope": f"{r.saturation_fraction * 100:.1f} % of the time ({sat})",
        "peak joint speed": (f"{r.peak_joint_speed_rad_s:.2f} rad/s = {r.peak_joint_speed_ratio * 100:.0f} % of "
                             f"the no-load speed ({r.peak_joint_speed_joint})"),
        "foot slip": f"{r.foot_slip_m * 1000:.0f} mm",
        "base roll / pitch at end": (f"{math.degrees(r.roll_at_end_rad):+.1f} / "
                                     f"{math.degrees(r.pitch_at_end_rad):+.1f} deg"),
        "simulation wall time": f"{r.sim_wall_s:.3f} s for {r.simulated_s:.2f} s simulated",
    }


def check(
    path: Annotated[Path, typer.Argument(help="Reference file (.npz) to play open loop.")],
    robot: Annotated[
        str | None,
        typer.Option(help="Robot (mos, g1, or a spec .toml). Default: the robot named in the reference."),
    ] = None,
    duration: Annotated[
        float | None, typer.Option(help="Seconds to simulate. Default: the reference's length.")
    ] = None,
    cycles: Annotated[
        int | None, typer.Option(help="Gait cycles to simulate (alternative to --duration); loops the steady cycle.")
    ] = None,
    json_out: Annotated[Path | None, typer.Option("--json", help="Write every figure to this JSON file.")] = None,
    plot: Annotated[
        Path | None, typer.Option(help="Figure of base height, forward position and tracking error (.png).")
    ] = None,
    video: Annotated[Path | None, typer.Option(help="Offscreen render of the reference run (.mp4).")] = None,
) -> None:
    """Play a reference open loop in MuJoCo, and hold its first posture as a control.

    Prints the verdict first (FALLS after N steps / STANDS), then the figures of both runs.
    Exit code 0 whenever the analysis ran, whatever the verdict.
    """
    if video is not None:
        os.environ.setdefault("MUJOCO_GL", "egl")  # must precede the first import of mujoco
    from gaitref import plotting
    from gaitref.atomic import FIGURE_SUFFIXES, check_writable, write_json_atomic
    from gaitref.authoring import reference
    from gaitref.errors import GaitrefError
    from gaitref.simulation.playback import MAX_CHECK_S, check_duration
    from gaitref.simulation.playback import check as run_check
    from gaitref_cli.reference_cmds import print_summary

    for out, suffixes in ((json_out, None), (plot, FIGURE_SUFFIXES), (video, (".mp4",))):
        if out is not None:
            check_writable(out, suffixes)
    if duration is not None and cycles is not None:
        raise GaitrefError("give --duration or --cycles, not both")
    if cycles is not None and not 1 <= cycles <= 10_000:
        raise GaitrefError(f"--cycles must be in [1, 10000] (got {cycles}); a check simulates at most "
                           f"{MAX_CHECK_S:.0f} s")
    if duration is not None:
        check_duration(duration)
    ref, r = reference.load_with_robot(path, robot)
    if cycles is not None:
        duration = check_duration(cycles * ref.gait.cycle_period)
    recorder = None
    if video is not None:
        from gaitref.simulation.scene import build_model
        from gaitref.simulation.video import VideoRecorder

        recorder = VideoRecorder(build_model(r), video, ref.dt)
    report, tr, ctrl = run_check(r, ref, duration, frame_callback=recorder)
    print(report.reference_run.verdict)
    print(f"control (first posture held): {report.control_run.verdict}")
    for note in report.notes:
        print(f"note: {note}")
    print_summary("reference run", _fmt_run(report.reference_run))
    print_summary("control run", _fmt_run(report.control_run))
    from contextlib import ExitStack

    from gaitref.atomic import atomic_output

    with ExitStack() as outputs:  # both files or neither: an interrupt while plotting leaves no JSON behind
        json_tmp = outputs.enter_context(atomic_output(json_out)) if json_out is not None else None
        plot_tmp = outputs.enter_context(atomic_output(plot)) if plot is not None else None
        if json_tmp is not None:
            write_json_atomic(json_tmp, report.to_dict())
        if plot_tmp is not None:
            plotting.plot_check(ref, {"reference": tr, "control": ctrl}, r.spec.fall_height, plot_tmp)
    for written in (json_out, plot):
        if written is not None:
            print(f"wrote {written}")
    if recorder is not None:
        recorder.close()
        print(f"wrote {video} ({len(recorder.frames)} frames)")


def register(app: typer.Typer) -> None:
    app.command()(check)
