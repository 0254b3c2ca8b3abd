"""``gaitref play``: an exported ONNX policy in a plain single-robot loop (see :mod:`gaitref.deploy.player`).

Imports neither torch nor the training code: what runs here is what a robot would run.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Annotated

import typer


def _viewer_available() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def play(
    policy: Annotated[Path, typer.Argument(
        metavar="RUN|POLICY.onnx", help="A training run folder, or a policy.onnx with its policy.json beside it.")],
    command: Annotated[
        str | None, typer.Option(help="Command vx,vy,wz [m/s, m/s, rad/s]. Default: the target it was trained for.")
    ] = None,
    schedule: Annotated[
        Path | None, typer.Option(help="TOML schedule: [[segment]] tables with seconds and command = [vx, vy, wz].")
    ] = None,
    seconds: Annotated[float, typer.Option(help="Seconds to play with --command (or the default command).")] = 10.0,
    robot: Annotated[
        str | None, typer.Option(help="Robot (mos, g1, or a spec .toml). Default: the robot named in policy.json.")
    ] = None,
    start: Annotated[
        str, typer.Option(help="'reference' (the reference's state at the phase, as training starts) or 'rest' "
                               "(standing still in the reference's posture).")
    ] = "reference",
    phase: Annotated[int, typer.Option(help="Starting frame of the reference cycle.")] = 0,
    training_physics: Annotated[
        bool, typer.Option(help="Use the physics the policy was trained on (policy.json; e.g. 5 ms, PGS at 4 "
                                "iterations) instead of the sim-to-sim setting (2.5 ms, Newton at 50 iterations).")
    ] = False,
    video: Annotated[Path | None, typer.Option(help="Write an offscreen render (.mp4) instead of opening a viewer.")]
    = None,
    viewer: Annotated[
        bool | None, typer.Option(help="Open MuJoCo's viewer. Default: when a display is available and no --video.")
    ] = None,
    json_out: Annotated[Path | None, typer.Option("--json", help="Write the report to this JSON file.")] = None,
) -> None:
    """Play a policy with ONNX Runtime in one simulated robot, physics unlike training's (sim-to-sim)."""
    from gaitref.errors import GaitrefError

    if command is not None and schedule is not None:
        raise GaitrefError("pass --command or --schedule, not both")
    use_viewer = _viewer_available() and video is None if viewer is None else viewer
    if use_viewer and video is not None:
        raise GaitrefError("--viewer and --video exclude each other")
    if use_viewer and not _viewer_available():
        raise GaitrefError("--viewer needs a display (DISPLAY is not set): use --video out.mp4")
    if video is not None or not use_viewer:
        os.environ.setdefault("MUJOCO_GL", "egl")
    from gaitref.atomic import check_writable
    from gaitref.deploy import player, policy_file
    from gaitref.deploy import schedule as schedules
    from gaitref.robot import BUILTIN_ROBOTS, load_robot

    onnx_path, meta_path = policy_file.policy_files(policy)
    info = policy_file.read_policy_info(meta_path)
    for out, suffixes in ((video, (".mp4",)), (json_out, None)):
        if out is not None:
            check_writable(out, suffixes)
    if schedule is not None:
        segments = schedules.read_schedule(schedule)
    else:
        cmd = schedules.parse_command(command) if command is not None else tuple(float(v) for v in info.target)
        segments = [schedules.make_segment(seconds, list(cmd), "--seconds")]
    name = robot if robot is not None else info.robot
    if robot is None and name not in BUILTIN_ROBOTS:
        name = _trained_spec(meta_path)  # a run folder records the spec it was trained with
        if name is None:
            raise GaitrefError(f"the policy is for robot {info.robot!r}, which is not built in: pass --robot spec.toml")
    r = load_robot(name)
    physics = info.training_physics if training_physics else player.SIM_TO_SIM_PHYSICS

    recorder, viewer_handle, callback = None, None, None
    if video is not None:
        from gaitref.simulation.video import VideoRecorder

        def callback(m, d, k):  # noqa: ANN001
            nonlocal recorder
            if recorder is None:
                recorder = VideoRecorder(m, video, info.control_dt)
            recorder(m, d, k)
    elif use_viewer:
        import time

        import mujoco.viewer

        def callback(m, d, k):  # noqa: ANN001
            nonlocal viewer_handle
            if viewer_handle is None:
                viewer_handle = mujoco.viewer.launch_passive(m, d)
            viewer_handle.sync()
            time.sleep(info.control_dt)  # about real time

    try:
        rep = player.play(r, onnx_path, info, segments, physics=physics, start=start, phase=phase,
                          frame_callback=callback)
    finally:
        if viewer_handle is not None:
            viewer_handle.close()
    _print_report(policy, rep, training_physics)
    if json_out is not None:
        from gaitref.atomic import write_json_atomic

        write_json_atomic(json_out, rep.to_dict())
    if recorder is not None:
        recorder.close()
        print(f"wrote {video}")


def _print_report(policy: Path, rep, training_physics: bool) -> None:  # noqa: ANN001
    w = rep.walk
    setting = "training's physics" if training_physics else "sim-to-sim physics (2.5 ms, 50 solver iterations)"
    if rep.fell_at_s is not None:
        verdict = f"FELL after {rep.fell_at_s:.2f} s"
    elif w.walks:
        c = w.target  # what player.judged_command judged the walk against
        verdict = f"WALKS at ({c[0]:+.2f}, {c[1]:+.2f}, {c[2]:+.2f}), the command it was judged against"
    else:
        verdict = "stays up; does not walk by the criterion (" + "; ".join(w.failed_checks) + ")"
    print(f"play {policy} ({setting}): {verdict}")
    for s in rep.segments:
        c, a, e = s.command, s.achieved, s.abs_error
        print(f"  {s.start_s:6.2f} s +{s.seconds:g} s  command {c[0]:+.2f} {c[1]:+.2f} {c[2]:+.2f}  achieved "
              f"{a[0]:+.3f} {a[1]:+.3f} {a[2]:+.3f}  |error| {e[0]:.3f} {e[1]:.3f} {e[2]:.3f}")
    print(f"  step frequency {w.step_frequency_hz:.2f} Hz (reference {w.reference_step_frequency_hz:.2f}); swing "
          f"clearance {w.swing_clearance_m * 1000:.0f} mm; double support {w.double_support_fraction * 100:.0f} %; "
          f"imitation RMS {w.imitation_rms_rad:.3f} rad; "
          f"at the torque-speed envelope {w.envelope_fraction * 100:.1f} %")


def register(app: typer.Typer) -> None:
    app.command()(play)


def _trained_spec(policy_json: Path) -> str | None:
    """The robot spec of the run folder holding ``policy_json`` (its ``config.json``), if that file still exists."""
    import json

    from gaitref.deploy import policy_file

    try:
        config = json.loads((Path(policy_json).parent / "config.json").read_text())
        spec = policy_file.trained_robot_spec(config) if isinstance(config, dict) else None
    except (OSError, ValueError):
        return None
    return spec if spec is not None and Path(spec).is_file() else None
