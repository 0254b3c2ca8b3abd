"""The studio's logic without a browser: re-make, check, save, what it opens, and the page's handlers on a
real viser server (``tests/test_studio_browser.py`` drives the page itself in Chromium)."""

from __future__ import annotations

import shlex
from pathlib import Path

import numpy as np
import pytest
from conftest import free_port

from gaitref.authoring import reference
from gaitref.errors import GaitrefError
from gaitref.studio.session import AuthorSession

REPO = Path(__file__).resolve().parents[1]
SHIPPED_POLICY = REPO / "examples" / "policies" / "mos_vx0.4"


@pytest.fixture
def session(mos):
    return AuthorSession(mos, "mos")


def test_a_change_re_makes_the_reference_with_it(session):
    slow = session.remake(vx=0.2)
    fast = session.remake(vx=0.4)
    assert slow.ok and fast.ok and fast.error is None
    assert fast.reference.gait.vx == 0.4
    travelled = fast.reference.base_pos[-1, 0] - fast.reference.base_pos[0, 0]
    assert travelled > 1.5 * (slow.reference.base_pos[-1, 0] - slow.reference.base_pos[0, 0])
    assert fast.path is not None and fast.keyframes is not None
    assert fast.at_limit.shape == fast.reference.joint_pos.shape


def test_a_bad_value_is_a_one_line_message_and_keeps_the_last_gait(session):
    session.remake(vx=0.3)
    a = session.remake(double_support=0.95)
    assert a.error == "double_support must be <= 0.8 (got 0.95)" and not a.ok
    assert session.params.double_support != 0.95 and session.params.vx == 0.3
    assert "\n" not in session.remake(step_period=float("nan")).error


def test_an_unreachable_gait_names_its_frame_and_keeps_the_paths(session):
    a = session.remake(vx=2.0)
    assert not a.ok and "out of reach at frame" in a.error
    assert a.failed_frame is not None and 0 <= a.failed_frame < len(a.path.time)
    with pytest.raises(GaitrefError, match="nothing to save"):
        session.save("x.npz")


def test_joints_at_a_limit_are_flagged(session, mos):
    a = session.remake(vx=0.0)
    assert not a.at_limit.any()
    low = session.remake(body_height=0.30)
    if low.ok:  # a crouch takes the knees towards their limit, or IK refuses it: either is shown
        q = low.reference.joint_pos
        near = (q - mos.q_min < 0.02) | (mos.q_max - q < 0.02)
        assert np.array_equal(low.at_limit, near)


def test_save_writes_what_the_equivalent_make_command_writes(session, tmp_path, cli):
    session.remake(vx=0.25, wz=0.3, swing_height=0.05)
    saved = session.save(tmp_path / "studio.npz")
    command = session.make_command(tmp_path / "make.npz")
    args = shlex.split(command)
    assert args[:2] == ["gaitref", "make"]
    code, _out, err = cli(args[1:])
    assert code == 0, err
    a, b = reference.load(saved), reference.load(tmp_path / "make.npz")
    assert a.meta["content_hash"] == b.meta["content_hash"]


def test_save_refuses_a_bad_path_with_one_line(session, tmp_path):
    with pytest.raises(GaitrefError, match="npz"):
        session.save(tmp_path / "ref.txt")
    with pytest.raises(GaitrefError):
        session.save(tmp_path / "missing" / "dir" / "ref.npz")


def test_check_gives_checks_verdicts(session):
    session.remake(vx=0.4)
    out = session.check(3.0)
    assert out.verdict.startswith("FALLS") and out.control_verdict.startswith("STANDS")
    assert out.reference_trace.fall_index is not None and out.control_trace.fall_index is None
    assert len(out.control_trace.time) == 150 > len(out.reference_trace.time)  # 3 s at 50 Hz; a fall ends early


def test_reachable_ranges_bracket_the_command(session):
    session.remake(vx=0.3)
    r = session.reachable(("vx",))
    assert r["vx"][0] < 0.0 < 0.3 < r["vx"][1]


def test_open_inputs_reads_each_kind_of_file(ref_file, tmp_path):
    from gaitref.studio.launch import open_inputs

    ref = open_inputs(ref_file)
    assert ref.session.params == reference.load(ref_file).gait and ref.library is None and ref.policy is None
    run = open_inputs(SHIPPED_POLICY)
    assert run.policy is not None and run.session.params.vx == pytest.approx(0.4)
    assert open_inputs(None, "g1").session.robot.name == "g1"
    with pytest.raises(GaitrefError, match="no such file"):
        open_inputs(tmp_path / "nothing.npz")
    (tmp_path / "notes.txt").write_text("hi")
    with pytest.raises(GaitrefError, match="expected a reference"):
        open_inputs(tmp_path / "notes.txt")
    (tmp_path / "bad.npz").write_bytes(b"not a zip")
    with pytest.raises(GaitrefError):
        open_inputs(tmp_path / "bad.npz")


def test_open_inputs_reads_a_library(mos, tmp_path):
    from gaitref.authoring import library as L
    from gaitref.studio.launch import open_inputs

    lib = L.build_library(mos, L.parse_grid("vx=0:0.2:0.1"), workers=1)
    L.save(lib, tmp_path / "lib.npz")
    got = open_inputs(tmp_path / "lib.npz")
    assert got.library is not None and got.library.shape == lib.shape



@pytest.fixture
def app(mos):
    viser = pytest.importorskip("viser")
    from gaitref.studio.app import Studio
    from gaitref.studio.launch import open_inputs

    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    inputs = open_inputs(SHIPPED_POLICY)
    studio = Studio(server, inputs.session, policy=inputs.policy)
    yield studio
    studio.stop()
    server.stop()


def test_the_page_handlers_re_make_and_report_bad_input(app):
    app.fields["vx"].value = 0.3
    app.on_change()
    assert "re-made in" in app.message.content and "frames" in app.summary.content
    assert "--vx 0.3" in app.command_text.content
    app.fields["double_support"].value = 0.95
    app.on_change()
    assert app.message.content == "**error:** double_support must be <= 0.8 (got 0.95)"
    app.fields["double_support"].value = 0.2
    app.on_change()
    assert "error" not in app.message.content


def test_the_page_check_and_save(app, tmp_path):
    app.fields["vx"].value = 0.4
    app.on_change()
    app.on_check()
    assert "FALLS" in app.verdict.content and app.check_image.visible
    assert app.playback.physics_qpos is not None and app.physics_view.root_frame.visible
    first = app.physics_view
    app.fields["vx"].value = 0.2
    app.on_change()  # a new reference: the old check's robot and verdict go
    assert not app.physics_view.root_frame.visible and app.verdict.content == ""
    assert app.playback.physics_qpos is None
    app.on_check()
    assert app.physics_view is first and first.root_frame.visible and app.playback.physics_qpos is not None
    app.out_path.value = str(tmp_path / "from_page.npz")
    app.on_save()
    assert (tmp_path / "from_page.npz").exists() and "wrote" in app.message.content
    app.out_path.value = str(tmp_path / "from_page.csv")
    app.on_save()
    assert app.message.content.startswith("**error:**") and not (tmp_path / "from_page.csv").exists()


def test_the_page_steers_the_policy(app):
    import time

    app._nudge(0, 1)
    assert app.command()[0] == pytest.approx(0.45)
    app._nudge(None, 0)
    assert not app.command().any()
    app.play_fields["vx"].value = 0.4  # the shipped policy's one target
    app._start_policy()
    time.sleep(3.0)
    app.stop()
    app._policy_thread.join(5)
    assert "t = " in app.play_status.content and "FELL" not in app.play_status.content
    assert np.isfinite(app.plot.data[2]).all() and len(app.plot.data[0]) > 50


@pytest.mark.parametrize("args, message", [
    (["studio", "nothing.npz"], "nothing.npz: no such file or folder"),
    (["studio", "--port", "0"], "--port must be in 1..65535 (got 0)"),
    (["studio", "--fps", "nan"], "--fps must be in 0.5..60 (got nan)"),
    (["studio", "--robot", "nobody"], "nobody"),
])
def test_bad_studio_arguments_give_one_line_errors(cli, tmp_path, monkeypatch, args, message):
    monkeypatch.chdir(tmp_path)
    code, _out, err = cli(args)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1


def test_the_library_tab_plays_a_picked_cycle_and_refuses_a_point_off_the_grid(mos, tmp_path):
    viser = pytest.importorskip("viser")
    from gaitref.authoring import library as L
    from gaitref.studio.app import Studio

    lib = L.build_library(mos, L.parse_grid("vx=0:0.2:0.1,wz=-0.5:0.5:0.5"), workers=1)
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        app = Studio(server, AuthorSession(mos, "mos"), library=lib)
        app.lib_fields["vx"].value, app.lib_fields["wz"].value = 0.15, 0.25
        app._guarded(app._show_cycle)
        assert "cycle at (+0.15, +0.00, +0.25)" in app.lib_info.content
        assert len(app.playback.q) == lib.frames and app.playback.at_limit is None
        app.lib_fields["vy"].value = 0.3  # the grid has vy = 0 only
        app._guarded(app._show_cycle)
        assert app.message.content.startswith("**error:**") and "\n" not in app.message.content
        app.stop()
    finally:
        server.stop()
