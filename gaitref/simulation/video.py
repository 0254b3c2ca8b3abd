"""Offscreen video of a simulation (MuJoCo's renderer, written as MP4 with imageio-ffmpeg).

Headless rendering needs ``MUJOCO_GL`` set *before* MuJoCo is first imported: ``egl`` (Mesa's
EGL, software rendering on machines without a GPU) or ``osmesa``. The ``gaitref`` CLI sets
``MUJOCO_GL=egl`` unless it is already set.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from gaitref.atomic import atomic_output
from gaitref.errors import GaitrefError


class VideoRecorder:
    """Renders every ``stride``-th control step from the scene's tracking camera.

    Args:
        model: compiled scene.
        path: output ``.mp4``; written atomically on :meth:`close`.
        control_dt: period of the callback [s]; the video plays in real time at ``fps``.
        width, height: frame size [px].
        fps: frames per second of the video.
    """

    def __init__(self, model: mujoco.MjModel, path: str | Path, control_dt: float, *,
                 width: int = 480, height: int = 360, fps: int = 25, camera: str = "track") -> None:
        try:
            self._renderer = mujoco.Renderer(model, height=height, width=width)
        except Exception as e:  # noqa: BLE001 - GL back-end failures surface as assorted errors
            raise GaitrefError(f"cannot render offscreen (MUJOCO_GL={os.environ.get('MUJOCO_GL', 'unset')}): {e}; "
                               "set MUJOCO_GL=egl or osmesa and install Mesa's EGL/OSMesa") from e
        self._renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
        self._renderer.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
        self.path = Path(path)
        self.fps = fps
        self.stride = max(1, round(1.0 / (fps * control_dt)))
        self.camera = camera
        self.frames: list[np.ndarray] = []

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData, k: int) -> None:
        if k % self.stride == 0:
            self._renderer.update_scene(data, camera=self.camera)
            self.frames.append(self._renderer.render().copy())

    def finish(self) -> list[np.ndarray]:
        """Release the renderer and return the frames (for :func:`write_side_by_side`)."""
        self._renderer.close()
        return self.frames

    def close(self) -> Path:
        """Encode the frames to :attr:`path` (temporary file, then rename)."""
        return write_video(self.path, self.finish(), self.fps)


def write_video(path: str | Path, frames: list[np.ndarray], fps: int) -> Path:
    """Encode ``frames`` (H, W, 3) uint8 as an H.264 MP4 at ``path``, atomically."""
    import imageio.v2 as imageio

    if not frames:
        raise GaitrefError("no video frames were rendered")
    with atomic_output(path) as tmp, imageio.get_writer(
        tmp, format="FFMPEG", fps=fps, codec="libx264", quality=7, macro_block_size=8, ffmpeg_log_level="error",
    ) as w:
        for f in frames:
            w.append_data(f)
    return Path(path)


def side_by_side(left: list[np.ndarray], right: list[np.ndarray], gap_px: int = 4) -> list[np.ndarray]:
    """Frames of two videos next to each other; the shorter one holds its last frame."""
    if not left or not right:
        raise GaitrefError("no video frames were rendered")
    n = max(len(left), len(right))
    gap = np.full((left[0].shape[0], gap_px, 3), 255, dtype=np.uint8)
    return [np.concatenate([left[min(i, len(left) - 1)], gap, right[min(i, len(right) - 1)]], axis=1)
            for i in range(n)]


def beside_open_loop_reference(robot: Any, ref: Any, seconds: float, frames: list[np.ndarray]) -> list[np.ndarray]:
    """``frames`` (a policy's video) on the right of the reference ``ref`` played open loop for ``seconds``
    (:func:`gaitref.simulation.playback.play`), the picture of what the policy learned beyond it."""
    from gaitref.simulation.playback import play
    from gaitref.simulation.scene import build_model

    left = VideoRecorder(build_model(robot), "unused.mp4", ref.dt)
    play(robot, ref, seconds, frame_callback=left)
    return side_by_side(left.finish(), frames)


def write_png(path: str | Path, frame: np.ndarray) -> Path:
    """One video frame ``(H, W, 3)`` uint8 as a PNG at ``path``, atomically."""
    import imageio.v2 as imageio

    with atomic_output(path) as tmp:
        imageio.imwrite(tmp, frame, format="png")
    return Path(path)
