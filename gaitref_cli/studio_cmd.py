"""``gaitref studio``: author, check and play gaits in the browser (:mod:`gaitref.studio`)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer


def studio(
    path: Annotated[Path | None, typer.Argument(
        metavar="[REF.npz|LIB.npz|RUN|POLICY.onnx]",
        help="Start from a reference (its gait), browse a gait library, or play a trained run / policy.onnx. "
             "Default: the robot's own gait at rest.")] = None,
    robot: Annotated[str | None, typer.Option(
        help="Built-in robot (mos, g1) or a robot spec .toml. Default: mos, or the robot named in the file.")] = None,
    host: Annotated[str, typer.Option(help="Address to serve on (127.0.0.1: this machine only).")] = "127.0.0.1",
    port: Annotated[int, typer.Option(help="Port to serve on (the next free one if it is taken).")] = 8080,
    fps: Annotated[float, typer.Option(help="Frames per second the robots are drawn at; lower it where the browser "
                                            "renders in software (no GPU) or the machine is slow.")] = 25.0,
) -> None:
    """Start the studio, a local web app: shape a gait with the command and gait fields and watch IK and physics
    follow; save the reference `gaitref make` would write; browse a library; steer a policy. Ctrl-C stops it."""
    from gaitref.errors import GaitrefError

    if not 1 <= port <= 65535:
        raise GaitrefError(f"--port must be in 1..65535 (got {port})")
    if not 0.5 <= fps <= 60:  # also refuses NaN
        raise GaitrefError(f"--fps must be in 0.5..60 (got {fps:g})")
    try:
        import viser
    except ImportError:
        raise GaitrefError("gaitref studio needs viser: pip install 'gaitref[studio]'") from None
    from gaitref.studio.launch import open_inputs

    inputs = open_inputs(path, robot)
    import logging

    logging.getLogger("websockets").setLevel(logging.CRITICAL)
    try:
        server = viser.ViserServer(host=host, port=port, label="gaitref studio", verbose=False)
    except OSError as e:
        raise GaitrefError(f"cannot serve on {host}:{port}: {e.strerror or e}") from None
    from gaitref.studio.app import Studio

    app = Studio(server, inputs.session, library=inputs.library, policy=inputs.policy, draw_hz=fps)
    print(f"gaitref studio ({inputs.what}): http://{host}:{server.get_port()}  (Ctrl-C stops it)", flush=True)
    try:
        app.run_forever()
    except KeyboardInterrupt:
        print("gaitref studio: stopped")
    finally:
        app.stop()
        server.stop()


def register(app: typer.Typer) -> None:
    app.command()(studio)
