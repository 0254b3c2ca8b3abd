"""Reference files: authoring, the v1 format, validation on load, atomic writes."""

from __future__ import annotations

import json
import zipfile

import numpy as np
import pytest

from gaitref.authoring import reference
from gaitref.authoring.gait import GaitParams
from gaitref.errors import IKError, ReferenceFileError


def test_round_trip_preserves_arrays_and_metadata(tmp_path, mos, mos_ref_04):
    """What load returns equals what was saved."""
    path = reference.save(mos_ref_04, tmp_path / "ref.npz")
    back = reference.load(path, mos)
    assert back.meta == mos_ref_04.meta
    for k, a in mos_ref_04.arrays.items():
        np.testing.assert_array_equal(back.arrays[k], a)


def test_file_is_plain_npz_without_pickles(tmp_path, mos_ref_04):
    """numpy.load with allow_pickle=False reads every entry; metadata is a JSON string."""
    path = reference.save(mos_ref_04, tmp_path / "ref.npz")
    with np.load(path, allow_pickle=False) as z:
        meta = json.loads(str(z["meta"]))
        assert meta["format_version"] == 1
        assert list(z["joint_names"]) == meta["joint_names"]
        assert z["joint_pos"].shape == (len(z["time"]), len(meta["joint_names"]))


def test_metadata_is_self_describing(mos, mos_ref_04):
    """Robot, model hash, joint order, dt, gait parameters and IK statistics are recorded."""
    m = mos_ref_04.meta
    assert m["robot"] == {"name": "mos", "model_hash": mos.model_hash}
    assert m["joint_names"] == list(mos.joint_names)
    assert m["dt"] == 0.02 and m["gait"]["vx"] == 0.4
    assert m["ik"]["residual_max"] < 1e-4
    assert m["content_hash"].startswith("sha256:")
    assert m["imitated_joints"] == list(mos.spec.left_leg + mos.spec.right_leg)


def test_joint_velocities_are_consistent_with_positions(mos_ref_04):
    """Integrating joint_vel over dt reproduces joint_pos (trapezoid rule)."""
    q, qd, dt = mos_ref_04.joint_pos, mos_ref_04.joint_vel, mos_ref_04.dt
    integrated = q[0] + np.concatenate([[np.zeros(q.shape[1])], np.cumsum((qd[1:] + qd[:-1]) * dt / 2, axis=0)])
    assert np.abs(integrated - q).max() < 0.05


def test_reference_cycles_are_periodic_after_the_first(mos_ref_04):
    """Joint positions repeat cycle to cycle once past the half step (cyclic playback is sound)."""
    n = mos_ref_04.meta["frames_per_cycle"]
    q = mos_ref_04.joint_pos
    np.testing.assert_allclose(q[n : 2 * n], q[2 * n : 3 * n], atol=1e-4)


def _tamper(src, dst, **replace_arrays):
    with np.load(src, allow_pickle=False) as z:
        data = {k: z[k] for k in z.files}
    data.update(replace_arrays)
    np.savez(dst, **data)


def test_modified_file_fails_its_content_hash(tmp_path, mos_ref_04):
    """Changing one number in a saved file is detected."""
    path = reference.save(mos_ref_04, tmp_path / "ref.npz")
    q = mos_ref_04.joint_pos.copy()
    q[3, 3] += 0.01
    _tamper(path, tmp_path / "bad.npz", joint_pos=q)
    with pytest.raises(ReferenceFileError, match="content hash"):
        reference.load(tmp_path / "bad.npz")


@pytest.mark.parametrize(
    "change, match",
    [
        (lambda m: m.update(format_version=99), "format_version"),
        (lambda m: m.pop("robot"), "robot"),
    ],
)
def test_bad_metadata_is_rejected(tmp_path, mos_ref_04, change, match):
    """Unknown versions and missing metadata raise ReferenceFileError."""
    path = reference.save(mos_ref_04, tmp_path / "ref.npz")
    meta = dict(mos_ref_04.meta)
    change(meta)
    _tamper(path, tmp_path / "bad.npz", meta=np.array(json.dumps(meta)))
    with pytest.raises(ReferenceFileError, match=match):
        reference.load(tmp_path / "bad.npz")


def test_nan_and_shape_errors_are_rejected(tmp_path, mos_ref_04):
    """NaN values and wrong shapes are reported by array name."""
    path = reference.save(mos_ref_04, tmp_path / "ref.npz")
    q = mos_ref_04.joint_pos.copy()
    q[0, 0] = np.nan
    _tamper(path, tmp_path / "nan.npz", joint_pos=q)
    with pytest.raises(ReferenceFileError, match="joint_pos.*NaN"):
        reference.load(tmp_path / "nan.npz")
    _tamper(path, tmp_path / "shape.npz", contact=np.zeros((3, 2), dtype=bool))
    with pytest.raises(ReferenceFileError, match="contact"):
        reference.load(tmp_path / "shape.npz")


def test_unreadable_and_foreign_files_are_rejected(tmp_path):
    """Missing files, text files, truncated archives and foreign npz files give clear errors."""
    with pytest.raises(ReferenceFileError, match="no such file"):
        reference.load(tmp_path / "missing.npz")
    (tmp_path / "text.npz").write_text("hello")
    with pytest.raises(ReferenceFileError, match="not an .npz"):
        reference.load(tmp_path / "text.npz")
    np.savez(tmp_path / "foreign.npz", x=np.zeros(3))
    with pytest.raises(ReferenceFileError, match="meta"):
        reference.load(tmp_path / "foreign.npz")


def test_truncated_file_is_rejected(tmp_path, mos_ref_04):
    """A file cut short (an interrupted copy) is not accepted."""
    path = reference.save(mos_ref_04, tmp_path / "ref.npz")
    data = path.read_bytes()
    (tmp_path / "cut.npz").write_bytes(data[: len(data) // 2])
    with pytest.raises(ReferenceFileError):
        reference.load(tmp_path / "cut.npz")
    assert zipfile.is_zipfile(path)


def test_wrong_robot_is_rejected(tmp_path, mos_ref_04, g1):
    """Loading a MOS reference for G1 names both robots."""
    path = reference.save(mos_ref_04, tmp_path / "ref.npz")
    with pytest.raises(ReferenceFileError, match="'mos'.*'g1'"):
        reference.load(path, g1)


def test_failed_write_leaves_no_file(tmp_path, mos_ref_04, monkeypatch):
    """If writing fails midway, neither the target nor a temporary file remains; the error names the target."""
    from gaitref.errors import OutputError

    def boom(*a, **k):
        raise OSError("disk full")

    monkeypatch.setattr(np, "savez_compressed", boom)
    with pytest.raises(OutputError, match=r"ref\.npz: disk full"):
        reference.save(mos_ref_04, tmp_path / "ref.npz")
    assert list(tmp_path.iterdir()) == []


def test_out_of_reach_command_reports_reachable_range(mos):
    """vx = 3 m/s fails naming frame, time and a reachable vx range that excludes 3 and includes 0.4."""
    p = GaitParams.for_robot(mos.spec.gait_defaults, vx=3.0, cycles=2)
    with pytest.raises(IKError) as info:
        reference.make_reference(mos, p)
    msg = str(info.value)
    assert "frame" in msg and "t = " in msg and "reachable vx in [" in msg
    lo, hi = (float(x) for x in msg.split("reachable vx in [")[1].split("]")[0].split(","))
    assert lo < -0.4 and 0.4 < hi < 3.0


def test_reachable_range_bounds_are_reachable(mos):
    """Just inside the reported vx bound the reference can be made; just outside it cannot."""
    p = GaitParams.for_robot(mos.spec.gait_defaults, cycles=2)
    lo, hi = reference.reachable_range(mos, p.with_(vx=2.0), "vx")
    reference.make_reference(mos, p.with_(vx=hi - 0.01))
    with pytest.raises(IKError):
        reference.make_reference(mos, p.with_(vx=hi + 0.02))
