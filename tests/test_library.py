"""Gait libraries (gaitref.authoring.library, `gaitref make --grid`): grid, build, interpolation, file format."""

from __future__ import annotations

import json
import zipfile

import numpy as np
import pytest

from gaitref.authoring import library as L
from gaitref.authoring import reference
from gaitref.authoring.gait import GaitParams

GRID = "vx=-0.2:0.6:0.4,vy=-0.1:0.1:0.1,wz=-0.5:0.5:0.5"  # 3 x 3 x 3; vx 0.6 is out of MOS's reach


@pytest.fixture(scope="module")
def lib(mos):
    return L.build_library(mos, L.parse_grid(GRID), workers=1)


def test_parse_grid_values_and_defaults():
    axes = L.parse_grid("vx=-0.4:0.6:0.1, wz=0.5")
    np.testing.assert_allclose(axes["vx"], np.round(np.arange(-0.4, 0.61, 0.1), 10))
    assert len(axes["vx"]) == 11 and axes["vx"][-1] == 0.6
    assert axes["vy"].tolist() == [0.0] and axes["wz"].tolist() == [0.5]


@pytest.mark.parametrize(("text", "match"), [
    ("", "at least one axis"), ("vz=0:1:0.1", "axis=start"), ("vx=0:1", "start:stop:step"),
    ("vx=1:0:0.1", "start <= stop"), ("vx=0:1:0.3", "does not land"), ("vx=0:1:0", "step > 0"),
    ("vx=a:b:c", "not numbers"), ("vx=0,vx=1", "twice"), ("vx=0:50:1", "at most 41"),
])
def test_bad_grids_are_one_line_errors(text, match):
    with pytest.raises(L.LibraryError, match=match):
        L.parse_grid(text)


def test_grid_points_are_the_steady_cycles_of_make_with_one_phase_convention(lib, mos):
    assert lib.shape == (3, 3, 3) and lib.frames == 30
    for vx, vy, wz in ((0.2, 0.0, 0.0), (0.2, -0.1, 0.0), (-0.2, 0.1, -0.5)):
        ref = reference.make_reference(mos, GaitParams.for_robot(mos.spec.gait_defaults, vx=vx, vy=vy, wz=wz,
                                                                 cycles=4))
        s0, s1 = ref.meta["steady_cycle"]
        right_first = vy < 0 or (vy == 0 and wz < 0)
        shift = 15 if right_first else 0  # the library's frame 0 is always the left foot's lift-off
        idx = tuple(int(np.argmin(np.abs(lib.axes[a] - v))) for a, v in zip(L.AXES, (vx, vy, wz), strict=True))
        np.testing.assert_allclose(lib.cycles["joint_pos"][idx], ref.joint_pos[s0 + shift:s1 + shift], atol=2e-4)
        np.testing.assert_array_equal(lib.contact, ref.contact[s0 + shift:s1 + shift])
    assert lib.contact[0].tolist() == [True, True] and not lib.contact[:, 0].all()  # both feet step
    first_left_swing = int(np.argmax(~lib.contact[:, 0]))
    assert first_left_swing < int(np.argmax(~lib.contact[:, 1]))  # left lifts first


def test_unreachable_points_are_reported_with_the_reachable_box(lib):
    assert not lib.reachable[2].any() and lib.reachable[:2].all()  # vx 0.6 m/s: out of reach
    assert len(lib.meta["unreachable"]) == 9 and all(u["command"][0] == 0.6 for u in lib.meta["unreachable"])
    assert "out of reach" in lib.meta["unreachable"][0]["why"]
    assert lib.reachable_box() == {"vx": (-0.2, 0.2), "vy": (-0.1, 0.1), "wz": (-0.5, 0.5)}
    with pytest.raises(L.LibraryError, match=r"which IK could not reach; reachable box: vx in \[-0.2, \+0.2\]"):
        lib.at(0.3, 0.0, 0.0)
    with pytest.raises(L.LibraryError, match="outside the library's wz range"):
        lib.at(0.0, 0.0, 0.8)


def test_the_cycles_peak_joint_speed_against_the_servo_limits_is_recorded(lib, mos, tmp_path):
    """meta["servo_speed"]: the highest |joint speed| / speed limit over the reachable cycles, where, and how many
    cycles exceed the limit (MOS's default shape asks its knees for more than the MX-64's no-load speed at 0.2 m/s)."""
    speed = lib.meta["servo_speed"]
    ratios = np.abs(lib.cycles["joint_vel"][lib.reachable]).max(axis=1) / mos.v_max  # (points, joints)
    assert speed["ratio_max"] == pytest.approx(ratios.max())
    assert speed["joint"] == mos.joint_names[int(np.argmax(ratios.max(axis=0)))]
    assert speed["cycles_over_limit"] == int((ratios.max(axis=1) > 1).sum()) and speed["cycles_over_limit"] > 0
    assert speed["joint"].endswith("knee_pitch") and speed["command"][0] in (-0.2, 0.2)
    line = L.load(L.save(lib, tmp_path / "lib.npz")).summary()["peak speed"]
    assert line.startswith(f"{speed['ratio_max'] * 100:.0f} % of the servo limit ({speed['joint']}")
    assert f"{speed['cycles_over_limit']} of 18 reachable cycles" in line
    older = L.GaitLibrary(lib.axes, lib.reachable, lib.cycles, lib.contact,
                          {k: v for k, v in lib.meta.items() if k != "servo_speed"})
    assert "peak speed" not in older.summary()  # a file written before the figure existed


def test_the_interpolant_reproduces_grid_points_exactly(lib):
    for ix in range(2):
        for iy in range(3):
            for iz in range(3):
                c = lib.at(lib.axes["vx"][ix], lib.axes["vy"][iy], lib.axes["wz"][iz])
                for name in L.CYCLE_FIELDS:
                    np.testing.assert_array_equal(getattr(c, name), lib.cycles[name][ix, iy, iz])


def test_between_grid_points_the_interpolant_is_multilinear_and_within_joint_limits(lib, mos):
    rng = np.random.default_rng(0)
    for _ in range(40):
        cmd = (rng.uniform(-0.2, 0.2), rng.uniform(-0.1, 0.1), rng.uniform(-0.5, 0.5))
        q = lib.at(*cmd).joint_pos
        assert np.all(q >= mos.q_min - 1e-12) and np.all(q <= mos.q_max + 1e-12)
        w = lib.weights(cmd)
        assert len(w) == 8 and sum(x for _, x in w) == pytest.approx(1.0)
    # halfway along vx the cycle is the mean of its two neighbours
    mid = lib.at(0.0, 0.0, 0.0).joint_pos
    np.testing.assert_allclose(mid, 0.5 * (lib.cycles["joint_pos"][0, 1, 1] + lib.cycles["joint_pos"][1, 1, 1]))
    # the blended base advances by the commanded speed over a cycle (the grid's own, interpolated)
    c = lib.at(0.1, 0.0, 0.0)
    travel = c.base_pos[-1, 0] - c.base_pos[0, 0] + c.base_lin_vel[-1, 0] * lib.dt
    assert travel / (lib.frames * lib.dt) == pytest.approx(0.1, abs=0.01)


def test_parallel_build_equals_serial_build(lib, mos):
    par = L.build_library(mos, L.parse_grid(GRID), workers=2)
    assert par.meta["build"]["workers"] == 2
    np.testing.assert_array_equal(par.reachable, lib.reachable)
    for name in L.CYCLE_FIELDS:
        np.testing.assert_array_equal(par.cycles[name], lib.cycles[name])


def test_file_round_trip_plain_numpy_and_corruption(lib, tmp_path, mos_ref_04):
    path = L.save(lib, tmp_path / "lib.npz")
    back = L.load(path)
    np.testing.assert_array_equal(back.cycles["joint_pos"], lib.cycles["joint_pos"])
    assert back.reachable_box() == lib.reachable_box() and L.is_library(path)
    with np.load(path, allow_pickle=False) as z:  # readable without gaitref, never unpickled
        meta = json.loads(str(z["meta"]))
        assert meta["kind"] == "gaitref-library" and meta["format_version"] == 1
        assert z["joint_pos"].shape == (3, 3, 3, 30, 20) and z["reachable"].dtype == bool
    # a modified array is caught by the content hash
    with np.load(path, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["joint_pos"] = arrays["joint_pos"] + 0.1
    bad = tmp_path / "bad.npz"
    np.savez(bad, **arrays)
    with pytest.raises(L.LibraryError, match="content hash"):
        L.load(bad)
    ref = reference.save(mos_ref_04, tmp_path / "ref.npz")
    assert not L.is_library(ref)
    with pytest.raises(L.LibraryError, match="not a gait library"):
        L.load(ref)
    (tmp_path / "junk.npz").write_bytes(b"PK\x03\x04junk")
    with pytest.raises(L.LibraryError, match="not a readable gait library"):
        L.load(tmp_path / "junk.npz")
    assert zipfile.is_zipfile(path)


def test_cli_make_grid_info_plot_and_errors(tmp_path, cli):
    out = tmp_path / "lib.npz"
    code, text, err = cli(["make", "--grid", "vx=0:0.6:0.3", "--out", out])
    assert code == 0, err
    assert "points         3, 2 reachable" in text and "unreachable (+0.6, +0, +0)" in text
    code, text, _ = cli(["info", out])
    assert code == 0 and "gaitref-library v1" in text and "reachable box  vx in [+0, +0.3] m/s" in text
    code, text, err = cli(["plot", out, "--out", tmp_path / "lib.png"])
    assert code == 0, err
    assert (tmp_path / "lib.png").stat().st_size > 10_000
    for argv, match in ((["make", "--grid", "vx=0:1", "--out", tmp_path / "x.npz"], "start:stop:step"),
                        (["make", "--grid", "vx=0.1", "--vx", "0.2", "--out", tmp_path / "x.npz"], "leave out --vx"),
                        (["make", "--grid", "vx=3", "--out", tmp_path / "x.npz"], "vx")):
        code, _, err = cli(argv)
        assert code == 2 and match in err and len(err.strip().splitlines()) == 1, err
        assert not (tmp_path / "x.npz").exists()
