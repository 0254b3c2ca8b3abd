"""``gaitref studio``: the web app (viser) over :mod:`gaitref.studio.session`.

Tabs:
- **Author**: the command and the gait shape as fields; every change re-makes the reference (IK), which plays
  kinematically with its body and sole paths, keyframes and the frame IK could not reach; joints at a limit turn
  red; the reachable range of each command component is computed in the background. **Check** runs
  ``gaitref check``'s physics, played beside the kinematic robot, with its verdict and figure. **Save** writes
  the file ``gaitref make`` would, and the page shows that command.
- **Library** (a gait library given): the reachable box as a map; a point's cycle plays.
- **Play** (a run or ``policy.onnx`` given): the policy in physics (``gaitref play``'s), steered by the
  fields, the joystick buttons or the keyboard (arrows, Q/E to turn, space to stop), with commanded and
  achieved velocity plotted live.

The page never takes the server down: every callback turns a failure into the one-line message the CLI
would print, shown at the top of the panel.
"""

from __future__ import annotations

import threading
import time
import traceback
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from gaitref.errors import GaitrefError
from gaitref.studio.session import (
    COMMAND_FIELDS,
    SHAPE_FIELDS,
    UNITS,
    AuthorSession,
    format_range,
    one_line,
)

#: Seconds without a change before the reachable ranges are searched.
REACH_DELAY_S = 0.3
#: Frames per second the robots are drawn at by default (``gaitref studio --fps``).
DRAW_HZ = 25.0
#: Where the physics copy stands beside the kinematic one, world [m] (to its right).
PHYSICS_OFFSET_Y_M = -0.5
#: Steps of the joystick buttons and keys: vx, vy [m/s], wz [rad/s].
JOYSTICK_STEP = (0.05, 0.05, 0.1)
#: Keyboard keys -> joystick button labels (pressed by a small script in the page).
KEYS = {"ArrowUp": "forward", "ArrowDown": "back", "ArrowLeft": "left", "ArrowRight": "right",
        "q": "turn left", "e": "turn right", " ": "stop"}
#: Seconds of the live plot.
PLOT_SECONDS = 10.0


def _label(f: str) -> str:
    u = UNITS[f]
    return f"{f} [{u}]" if u else f


def _figure(plot: Any, *args: Any) -> np.ndarray:
    """The RGB pixels of ``plot(*args, out_png)`` (a :mod:`gaitref.plotting` function), drawn in a temporary
    file."""
    import tempfile

    import imageio.v3 as iio

    with tempfile.TemporaryDirectory() as tmp:
        img = iio.imread(plot(*args, Path(tmp) / "figure.png"))
    return img[..., :3] if img.ndim == 3 and img.shape[2] == 4 else img


def _keyboard_html() -> str:
    """A hidden image whose load error installs the key handler: keys click the joystick buttons by label
    (viser has no keyboard events of its own)."""
    pairs = ",".join(f"{k!r}:{v!r}" for k, v in KEYS.items())
    js = ("if(!window.__gaitrefKeys){window.__gaitrefKeys=1;const m={" + pairs + "};"
          "document.addEventListener('keydown',function(ev){const t=ev.target;"
          "if(t&&(t.tagName==='INPUT'||t.tagName==='TEXTAREA'))return;const l=m[ev.key];if(!l)return;"
          "for(const b of document.querySelectorAll('button')){if(b.textContent.trim()===l){b.click();"
          "ev.preventDefault();break;}}});}")
    return f'<img src="data:," style="display:none" onerror="{js}">keyboard: arrows, Q/E turn, space stops'


@dataclass
class _Playback:
    """What the animation loop draws: per-frame poses of the kinematic robot (and of the physics one)."""

    base_pos: np.ndarray
    base_quat_xyzw: np.ndarray
    q: np.ndarray
    at_limit: np.ndarray | None
    dt: float
    physics_qpos: np.ndarray | None = None


class Studio:
    """The app: builds the page on ``server`` for ``session`` (and a library, a policy) and animates it.

    Args:
        server: a started ``viser.ViserServer``.
        session: the authoring state.
        library: a :class:`gaitref.authoring.library.GaitLibrary` to browse, or None.
        policy: (onnx path, :class:`gaitref.deploy.policy_file.PolicyInfo`) to play, or None.
        draw_hz: frames per second the robots are drawn at (each frame is a message per body to every page).
    """

    def __init__(self, server: Any, session: AuthorSession, *, library: Any = None, policy: Any = None,
                 draw_hz: float = DRAW_HZ) -> None:
        from gaitref.simulation.scene import build_model
        from gaitref.studio.view import RobotView

        self.server, self.session, self.library, self.policy = server, session, library, policy
        self.draw_hz = float(draw_hz)
        self.lock = threading.RLock()
        self._generation = 0
        self._stop = threading.Event()
        self.playback: _Playback | None = None
        robot = session.robot
        model = build_model(robot)
        server.scene.set_up_direction("+z")
        # no shadows and no environment map: cheap to draw in a software renderer, and nothing fetched from the
        # internet (viser's HDRIs are downloaded by the browser)
        server.scene.configure_default_lights(cast_shadow=False)
        server.scene.configure_environment_map(hdri=None)
        server.scene.add_light_hemisphere("/sky", intensity=2.0)
        h = float(robot.spec.gait_defaults.get("body_height", 0.4))
        self.floor = server.scene.add_grid("/floor", width=24 * h, height=12 * h, cell_size=h / 2)
        self._floor_step_m = 2 * h  # the floor follows a walking policy in whole steps of its grid
        server.initial_camera.position = (-1.5 * h, -4.0 * h, 2.2 * h)
        server.initial_camera.look_at = (1.5 * h, -0.6 * h, 0.6 * h)
        self.kinematic = RobotView(server, model, robot, "/kinematic")
        self.physics_view: Any = None
        self._model = model
        self._build_gui()
        self.on_change()

    # -- the page ---------------------------------------------------------------------------------
    def _build_gui(self) -> None:
        gui = self.server.gui
        gui.configure_theme(control_width="large")
        self.message = gui.add_markdown("")
        tabs = gui.add_tab_group()
        with tabs.add_tab("Author"):
            values = self.session.values()
            self.fields = {}
            for f in (*COMMAND_FIELDS, *SHAPE_FIELDS):
                step = 0.01 if f in ("vx", "vy", "double_support") else 0.05 if f == "wz" else 0.005
                h = gui.add_number(_label(f), initial_value=round(values[f], 4), step=step)
                h.on_update(lambda _e: self.on_change())
                self.fields[f] = h
            self.summary = gui.add_markdown("")
            self.reach = gui.add_markdown("reachable: computing ...")
            self.check_button = gui.add_button("Check (open-loop physics)")
            self.check_button.on_click(lambda _e: self._in_background(self.on_check))
            self.verdict = gui.add_markdown("")
            self.check_image = gui.add_image(np.full((8, 8, 3), 255, np.uint8), label="check", visible=False)
            self.out_path = gui.add_text("save to", initial_value="ref.npz")
            self.save_button = gui.add_button("Save reference")
            self.save_button.on_click(lambda _e: self.on_save())
            self.command_text = gui.add_markdown("")
        if self.library is not None:
            with tabs.add_tab("Library"):
                self._build_library(gui)
        if self.policy is not None:
            with tabs.add_tab("Play"):
                self._build_play(gui)

    def say(self, text: str, *, error: bool = False) -> None:
        """The message line at the top of the panel."""
        self.message.content = f"**error:** {text}" if error else text

    def _in_background(self, fn: Any) -> None:
        threading.Thread(target=self._guarded, args=(fn,), daemon=True).start()

    def _guarded(self, fn: Any, *args: Any) -> None:
        try:
            fn(*args)
        except GaitrefError as e:
            self.say(one_line(e), error=True)
        except Exception as e:  # noqa: BLE001 - the server must outlive any failure of one request
            traceback.print_exc()
            self.say(f"internal error: {one_line(e)}", error=True)

    # -- author -----------------------------------------------------------------------------------
    def on_change(self) -> None:
        """A field changed: re-make, redraw the paths, restart the reachable-range search."""
        self._guarded(self._remake)

    def _remake(self) -> None:
        from gaitref.studio.view import draw_paths

        changes = {f: float(h.value) for f, h in self.fields.items()}
        with self.lock:
            a = self.session.remake(**changes)
            self._generation += 1
            gen = self._generation
        if a.error:
            self.say(a.error, error=True)
        else:
            self.say(f"re-made in {a.remake_s * 1000:.0f} ms")
        if a.path is not None:
            draw_paths(self.server, "/paths", a.path, a.keyframes, failed_frame=a.failed_frame)
        if a.reference is not None:
            ref = a.reference
            limited = [n for n, hit in zip(ref.joint_names, a.at_limit.any(axis=0), strict=True) if hit]
            self.summary.content = (
                f"**{ref.n_frames} frames**, {ref.duration:.1f} s; IK residual max "
                f"{ref.meta['ik']['residual_max'] * 1000:.2f} mm; joint-limit margin "
                f"{ref.meta['ik']['joint_limit_margin']:.3f} rad ({ref.meta['ik']['joint_limit_margin_joint']}); "
                + (f"at a limit (red): {', '.join(limited)}" if limited else "no joint at a limit"))
            self.playback = _Playback(base_pos=ref.base_pos, base_quat_xyzw=ref.base_quat_xyzw, q=ref.joint_pos,
                                      at_limit=a.at_limit, dt=ref.dt)
            self.command_text.content = f"equivalent: `{self.session.make_command(self.out_path.value)}`"
        else:
            self.summary.content = "no reference: IK cannot realise this gait (red: the first unreachable frame)"
            self.command_text.content = ""
        self.verdict.content = ""
        self.check_image.visible = False
        self.physics_view_visible(False)
        self.reach.content = "reachable: computing ..."
        threading.Thread(target=self._guarded, args=(self._reach, gen), daemon=True).start()

    def _reach(self, gen: int) -> None:
        """The reachable ranges for generation ``gen`` of the parameters, after :data:`REACH_DELAY_S` without a
        newer change (a newer change cancels the search: it must not slow the re-make down)."""
        def stale() -> bool:
            return gen != self._generation

        if self._stop.wait(REACH_DELAY_S) or stale():
            return
        with self.lock:
            params = self.session.params  # generation gen's, whatever edits come later
        got = self.session.reachable(params=params, cancelled=stale)
        if not stale():
            self.reach.content = "reachable (others as set): " + "; ".join(
                f"{f} {format_range(lo, hi, UNITS[f])}" for f, (lo, hi) in got.items())

    def physics_view_visible(self, visible: bool) -> None:
        if self.physics_view is not None:
            self.physics_view.root_frame.visible = visible

    def on_check(self) -> None:
        """Run the open-loop check of the current reference; play its physics beside the kinematic robot."""
        from gaitref import plotting
        from gaitref.studio.view import RobotView

        with self.lock:
            gen = self._generation
            a = self.session.authored
        if a is None or a.reference is None:
            raise GaitrefError(f"nothing to check: {a.error if a else 'no reference'}")
        self.verdict.content = "checking (open loop and holding still) ..."
        self.check_button.disabled = True
        try:
            out = self.session.check()
        finally:
            self.check_button.disabled = False
        if gen != self._generation:
            return
        self.check_image.image = _figure(plotting.plot_check, a.reference, {"reference": out.reference_trace,
                                                                              "control": out.control_trace},
                                         self.session.robot.spec.fall_height)
        self.check_image.visible = True
        self.verdict.content = (f"**{out.verdict}**  \ncontrol (first posture held): {out.control_verdict}  \n"
                                + "".join(f"note: {n}  \n" for n in out.notes)
                                + f"(simulated in {out.wall_s:.1f} s; the physics robot is the blue one)")
        if self.physics_view is None:
            self.physics_view = RobotView(self.server, self._model, self.session.robot, "/physics",
                                          offset_m=(0.0, PHYSICS_OFFSET_Y_M, 0.0), color=(120, 160, 220))
        self.physics_view_visible(True)
        from gaitref.simulation.playback import trace_qpos

        tr = out.reference_trace
        if self.playback is not None:
            qpos = trace_qpos(self._model, self.physics_view.index, tr)
            self.playback = replace(self.playback, physics_qpos=qpos)

    def on_save(self) -> None:
        def save() -> None:
            path = self.session.save(self.out_path.value)
            self.say(f"wrote {path}; the same as `{self.session.make_command(path)}`")
        self._guarded(save)

    # -- library ----------------------------------------------------------------------------------
    def _build_library(self, gui: Any) -> None:
        from gaitref import plotting
        from gaitref.authoring.library import AXES, format_box

        lib = self.library
        gui.add_image(_figure(plotting.plot_library, lib), label="reachable grid (dots) and box")
        gui.add_markdown(f"reachable box: {format_box(lib.reachable_box())}")
        self.lib_fields = {}
        for a in AXES:
            v = lib.axes[a]
            lo, hi = float(v[0]), float(v[-1])
            step = float(np.min(np.diff(v))) / 2 if len(v) > 1 else 0.05  # half the grid's spacing
            self.lib_fields[a] = gui.add_slider(_label(a), min=lo, max=max(hi, lo + 1e-6), step=step,
                                                initial_value=float(np.clip(0.0, lo, hi)))
        show = gui.add_button("Show this cycle")
        show.on_click(lambda _e: self._guarded(self._show_cycle))
        self.lib_info = gui.add_markdown("")

    def _show_cycle(self) -> None:
        from gaitref.rotations import yaw_quat_xyzw

        c = self.library.at(*(float(self.lib_fields[a].value) for a in ("vx", "vy", "wz")))
        self.playback = _Playback(base_pos=c.base_pos, base_quat_xyzw=yaw_quat_xyzw(c.base_yaw), q=c.joint_pos,
                                  at_limit=None, dt=self.library.dt)
        self.lib_info.content = (f"cycle at ({c.command[0]:+.2f}, {c.command[1]:+.2f}, {c.command[2]:+.2f}): "
                                 f"{len(c.base_yaw)} frames, IK residual max {c.ik_residual.max() * 1000:.2f} mm")
        self.say("playing the library's cycle (the Author tab's next change plays its reference again)")

    # -- play -------------------------------------------------------------------------------------
    def _build_play(self, gui: Any) -> None:
        import viser.uplot as uplot

        _onnx, info = self.policy
        target = [float(v) for v in info.target]
        self.play_fields = {f: gui.add_number(_label(f), initial_value=target[i], step=JOYSTICK_STEP[i])
                            for i, f in enumerate(COMMAND_FIELDS)}
        with gui.add_folder("joystick"):
            for label, axis, sign in (("forward", 0, 1), ("back", 0, -1), ("left", 1, 1), ("right", 1, -1),
                                      ("turn left", 2, 1), ("turn right", 2, -1)):
                b = gui.add_button(label)
                b.on_click(lambda _e, axis=axis, sign=sign: self._nudge(axis, sign))
            gui.add_button("stop").on_click(lambda _e: self._nudge(None, 0))
            gui.add_html(_keyboard_html())
        self.follow = gui.add_checkbox("camera follows the robot", initial_value=True)
        self.play_button = gui.add_button("Start / restart the policy")
        self.play_button.on_click(lambda _e: self._start_policy())
        self.play_status = gui.add_markdown("")
        x = np.zeros(2)
        self.plot = gui.add_uplot(
            data=(x, x, x, x, x),
            series=(uplot.Series(label="t [s]"), uplot.Series(label="vx commanded", stroke="black"),
                    uplot.Series(label="vx achieved", stroke="red"), uplot.Series(label="wz commanded", stroke="gray"),
                    uplot.Series(label="wz achieved", stroke="blue")),
            title="commanded vs achieved, one gait cycle's mean (vx m/s, wz rad/s)", aspect=1.6)
        self._policy_thread: threading.Thread | None = None
        self._policy_stop = threading.Event()

    def command(self) -> np.ndarray:
        return np.array([float(self.play_fields[f].value) for f in COMMAND_FIELDS])

    def _nudge(self, axis: int | None, sign: int) -> None:
        if axis is None:
            for h in self.play_fields.values():
                h.value = 0.0
            return
        h = self.play_fields[COMMAND_FIELDS[axis]]
        h.value = round(float(h.value) + sign * JOYSTICK_STEP[axis], 3)

    def _start_policy(self) -> None:
        if self._policy_thread is not None:
            self._policy_stop.set()
            self._policy_thread.join()
        self._policy_stop = threading.Event()
        self._policy_thread = threading.Thread(target=self._guarded, args=(self._run_policy, self._policy_stop),
                                               daemon=True)
        self._policy_thread.start()

    def _run_policy(self, stop: threading.Event) -> None:
        from gaitref.deploy.player import PolicySim

        onnx, info = self.policy
        sim = PolicySim(self.session.robot, onnx, info, self.command())
        dt = sim.physics.control_dt
        n = int(PLOT_SECONDS / dt)
        hist = np.full((5, n), np.nan)  # t, vx commanded, vx achieved, wz commanded, wz achieved: the last n
        raw = np.zeros((max(1, round(2 * info.step_period_s / dt)), 2))  # the last gait cycle's vx, wz
        self.playback = None  # the policy owns the kinematic robot now
        k, t_next, fell_at = 0, time.perf_counter(), None
        seen_xy = sim.data.qpos[:2].copy()
        draw_every = max(1, round(1.0 / (self.draw_hz * dt)))
        while not stop.is_set() and not self._stop.is_set():
            cmd = self.command()
            sim.step(cmd)
            v = sim.base_velocity()[0]
            raw[k % len(raw)] = (v[0], sim.data.qvel[5])
            mean = raw[: min(k + 1, len(raw))].mean(axis=0)
            hist = np.roll(hist, -1, axis=1)
            hist[:, -1] = (k * dt, cmd[0], mean[0], cmd[2], mean[1])
            if sim.fallen and fell_at is None:
                fell_at = k * dt
            if k % draw_every == 0:
                self.kinematic.pose_qpos(sim.data.qpos.copy())
            if k % 5 == 0 and self.follow.value:
                seen_xy = self._follow_camera(sim.data.qpos[:2].copy(), seen_xy)
            if k % 10 == 0:
                ok = ~np.isnan(hist[0])  # the columns filled so far
                self.plot.data = tuple(hist[i][ok] for i in range(5))
                self.play_status.content = (f"t = {k * dt:.1f} s; command ({cmd[0]:+.2f}, {cmd[1]:+.2f}, "
                                            f"{cmd[2]:+.2f}); achieved ({mean[0]:+.2f}, {mean[1]:+.2f}) "
                                            "over the last cycle"
                                            + (f"; **FELL** at {fell_at:.1f} s" if fell_at is not None else ""))
            k += 1
            t_next += dt
            time.sleep(max(0.0, t_next - time.perf_counter()))

    def _follow_camera(self, xy: np.ndarray, seen_xy: np.ndarray) -> np.ndarray:
        """Move every client's camera (and its target) by the robot's travel since ``seen_xy``."""
        delta = np.array([*(xy - seen_xy), 0.0])
        self.floor.position = (*(np.round(xy / self._floor_step_m) * self._floor_step_m), 0.0)
        for client in self.server.get_clients().values():
            cam = client.camera
            with client.atomic():
                cam.look_at = cam.look_at + delta
                cam.position = cam.position + delta
        return xy

    # -- animation --------------------------------------------------------------------------------
    def run_forever(self) -> None:
        """Draw the current playback at ``draw_hz`` until :meth:`stop`."""
        t0 = time.perf_counter()
        while not self._stop.is_set():
            pb = self.playback
            if pb is not None:
                n = len(pb.q)
                k = int((time.perf_counter() - t0) / pb.dt) % max(n, 1)
                try:
                    self.kinematic.pose(pb.base_pos[k], pb.base_quat_xyzw[k], pb.q[k],
                                        pb.at_limit[k] if pb.at_limit is not None else None)
                    if pb.physics_qpos is not None and self.physics_view is not None:
                        self.physics_view.pose_qpos(pb.physics_qpos[min(k, len(pb.physics_qpos) - 1)])
                except Exception:  # noqa: BLE001 - a pose of a stale playback; the next frame draws the new one
                    pass
            self._stop.wait(1.0 / self.draw_hz)

    def stop(self) -> None:
        self._stop.set()
        if self.policy is not None and getattr(self, "_policy_thread", None) is not None:
            self._policy_stop.set()
