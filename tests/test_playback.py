"""Open-loop playback (gaitref check): the paper's references fall, the robot itself stands."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import mujoco
import numpy as np
import pytest

from gaitref.authoring import reference
from gaitref.authoring.gait import GaitParams
from gaitref.simulation.playback import check, count_touchdowns, joint_targets, play
from gaitref.simulation.scene import SceneIndex, build_model, geom_bottom, place_on_floor, set_state


@pytest.fixture(scope="module")
def paper_refs(mos):
    return {vx: reference.make_reference(mos, GaitParams.for_robot(mos.spec.gait_defaults, vx=vx, cycles=10))
            for vx in (-0.4, 0.15, 0.4)}


@pytest.mark.parametrize("vx", [-0.4, 0.15, 0.4])
def test_paper_references_fall_within_three_steps(mos, paper_refs, vx):
    """Played open loop, each of the paper's MOS references falls within 3 physics steps."""
    report, tr, _ = check(mos, paper_refs[vx])
    run = report.reference_run
    assert run.fell, run.verdict
    assert run.steps <= 3, run.verdict
    assert run.verdict.startswith(f"FALLS after {run.steps} step")
    assert tr.base_pos[tr.fall_index, 2] < mos.spec.fall_height


@pytest.mark.parametrize("vx", [-0.4, 0.15, 0.4])
def test_holding_the_first_posture_stands_for_the_whole_duration(mos, paper_refs, vx):
    """The control run (first posture held) stands for the full duration: the model is sound."""
    report, _, ctrl = check(mos, paper_refs[vx])
    assert not report.control_run.fell, report.control_run.verdict
    assert report.control_run.verdict == f"STANDS for {report.duration_s:.1f} s"
    assert ctrl.time[-1] == pytest.approx(report.duration_s)
    assert not [n for n in report.notes if n.startswith("model:") or "standing" in n or "stand still" in n]
    # the casual references ask for more joint speed than the servos have, and check says so
    speed = ref_speed = paper_refs[vx].meta["ik"]["speed_ratio_max"]
    assert (ref_speed > 1.0) == any("no-load speed" in n for n in report.notes), (speed, report.notes)


def test_g1_reference_runs_through_check(g1):
    """A G1 reference plays, with a verdict, and the held G1 posture stands."""
    ref = reference.make_reference(g1, GaitParams.for_robot(g1.spec.gait_defaults, vx=0.3, cycles=4))
    report, _, _ = check(g1, ref)
    assert report.reference_run.verdict.split()[0] in ("FALLS", "STANDS")
    assert not report.control_run.fell


def test_initial_state_rests_the_feet_on_the_floor(mos, paper_refs):
    """The first frame starts with the lowest foot point exactly at z = 0: no penetration, no drop."""
    ref = paper_refs[0.4]
    m = build_model(mos)
    d = mujoco.MjData(m)
    idx = SceneIndex(m, mos)
    set_state(m, d, idx, ref.base_pos[0], ref.base_quat_xyzw[0], ref.joint_pos[0])
    place_on_floor(m, d, idx)
    bottoms = [geom_bottom(m, d, g) for geoms in idx.foot_geoms for g in geoms]
    assert min(bottoms) == pytest.approx(0.0, abs=1e-9)
    assert max(bottoms) < 1e-3  # both feet flat on the floor, side by side


def test_touchdowns_are_counted_after_two_samples_in_the_air():
    """A foot that leaves the floor for >= 2 samples and comes back is one step; a 1-sample flicker is not."""
    c = np.ones((12, 2), dtype=bool)
    c[2:5, 0] = False   # left: 3 samples in the air -> step
    c[7:8, 1] = False   # right: 1-sample flicker -> no step
    c[9:11, 1] = False  # right: 2 samples -> step
    assert count_touchdowns(c) == 2
    assert count_touchdowns(c, upto=6) == 1


def test_targets_past_the_end_loop_the_steady_cycle_in_phase(paper_refs):
    """Beyond the reference, targets continue the steady cycle so the phase keeps advancing."""
    ref = paper_refs[0.15]
    n, fpc = ref.n_frames, ref.meta["frames_per_cycle"]
    t = joint_targets(ref, n + fpc)
    np.testing.assert_allclose(t[n : n + fpc], ref.joint_pos[n - fpc : n], atol=1e-4)


def test_hold_first_keeps_the_first_posture(mos, paper_refs):
    """The control run commands the reference's first joint positions throughout."""
    tr = play(mos, paper_refs[0.4], 1.0, hold_first=True)
    np.testing.assert_array_equal(tr.q_target, np.tile(paper_refs[0.4].joint_pos[0], (len(tr.time), 1)))


def _cli(args: list[str], **env) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "gaitref_cli.main", *args], capture_output=True, text=True,
                          env={**os.environ, "PYTHONWARNINGS": "ignore", **env})


@pytest.mark.slow
def test_check_command_writes_json_plot_and_video(tmp_path, paper_refs):
    """The CLI prints the verdict first and writes JSON with every figure, a plot and a non-blank video."""
    path = reference.save(paper_refs[0.4], tmp_path / "ref.npz")
    res = _cli(["check", str(path), "--duration", "1.2", "--json", str(tmp_path / "c.json"),
                "--plot", str(tmp_path / "c.png"), "--video", str(tmp_path / "c.mp4")], MUJOCO_GL="egl")
    assert res.returncode == 0, res.stderr
    assert res.stdout.splitlines()[0].startswith("FALLS after")
    data = json.loads((tmp_path / "c.json").read_text())
    for key in ("verdict", "steps", "distance_m", "intended_distance_m", "heading_drift_rad",
                "tracking_error_peak_rad", "saturation_fraction", "saturated_joints", "foot_slip_m",
                "roll_at_end_rad", "pitch_at_end_rad"):
        assert key in data["reference_run"] and key in data["control_run"]
    assert (tmp_path / "c.png").stat().st_size > 10_000
    import imageio.v2 as imageio

    with imageio.get_reader(str(tmp_path / "c.mp4"), format="FFMPEG") as reader:
        frames = [f for f in reader]
    assert len(frames) >= 5
    for f in (frames[0], frames[-1]):
        assert f.std() > 10  # not a blank image
    assert np.abs(frames[0].astype(float) - frames[-1].astype(float)).mean() > 1  # the scene changed


@pytest.mark.parametrize("kind", ["missing", "corrupt", "wrong_robot", "version"])
def test_check_rejects_bad_references_with_exit_2(tmp_path, paper_refs, kind):
    """Missing, corrupt, other-robot and unknown-version files: one line on stderr, exit code 2."""
    path = reference.save(paper_refs[0.4], tmp_path / "ref.npz")
    args = ["check", str(path)]
    if kind == "missing":
        args = ["check", str(tmp_path / "nope.npz")]
    elif kind == "corrupt":
        path.write_bytes(path.read_bytes()[:500])
    elif kind == "wrong_robot":
        args += ["--robot", "g1"]
    else:
        with np.load(path, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
        meta = json.loads(str(data["meta"]))
        meta["format_version"] = 7
        data["meta"] = np.array(json.dumps(meta))
        np.savez(path, **data)
    res = _cli(args)
    assert res.returncode == 2
    assert len(res.stderr.strip().splitlines()) == 1 and "Traceback" not in res.stderr


def test_legs_overlap_sees_crossed_legs_and_none_in_a_sideways_reference(mos, paper_refs, monkeypatch):
    """legs_overlap_m finds a hip rolled into the other leg, not a standing posture; MOS's sideways references
    keep their legs apart, and check says so when a reference does not (the feet placed without the lateral
    widening, which closes them to foot_spacing - |vy| T)."""
    from gaitref.authoring import keyframes
    from gaitref.simulation.scene import legs_overlap_m

    model = build_model(mos)
    idx = SceneIndex(model, mos)
    stand = paper_refs[0.15].joint_pos[0]
    roll = mos.joint_names.index("left_hip_roll")
    crossed = [stand.copy() for _ in range(2)]
    crossed[0][roll] += 0.35
    crossed[1][roll] -= 0.35
    postures = np.array([stand, *crossed])
    depth = legs_overlap_m(model, idx, np.tile([0.0, 0.0, 0.5], (3, 1)), np.zeros(3), postures)
    assert depth[0] == 0.0 and depth[1:].max() > 0.005, depth

    def sideways(vy):
        return reference.make_reference(mos, GaitParams.for_robot(mos.spec.gait_defaults, vy=vy, cycles=2),
                                        explain=False)

    for vy in (0.15, -0.15):
        ref = sideways(vy)
        assert legs_overlap_m(model, idx, ref.base_pos, ref.base_yaw, ref.joint_pos).max() == 0.0
    assert not any("legs pass through" in n for n in check(mos, ref, 1.0)[0].notes)
    monkeypatch.setattr(keyframes, "stance_half_width", lambda p: 0.5 * p.foot_spacing)
    ref = sideways(0.15)
    assert legs_overlap_m(model, idx, ref.base_pos, ref.base_yaw, ref.joint_pos).max() > 0.005
    report, _, _ = check(mos, ref, 1.0)
    assert any("legs pass through each other" in n for n in report.notes), report.notes
