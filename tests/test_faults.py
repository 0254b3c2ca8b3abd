"""Hostile inputs and faults: the promise of docs/reliability.md.

Exit code 2 with one line on stderr for bad input (130 for an interrupt), never a traceback,
the previous file at --out unchanged, nothing unpickled, a run always resumable. The files
are made here: truncated, bit-flipped and crafted references, crafted pickles, and signals
sent to real ``gaitref`` processes at random moments.
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest
from conftest import copy_run

from gaitref.authoring import reference
from gaitref.authoring.gait import GaitParams
from gaitref.errors import ReferenceFileError

GAITREF = [sys.executable, "-m", "gaitref_cli.main"]
TINY = ["--envs", "8", "--steps", "4", "--hidden", "8,8", "--eval-seconds", "0.5", "--save-interval", "1"]


def assert_one_line_error(code: int, err: str, expected_code: int = 2, match: str | None = None) -> None:
    """The promise for bad input: the exit code, a single stderr line, no traceback."""
    assert code == expected_code, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    if match is not None:
        assert match in lines[0], lines[0]


def _main(args: list) -> int:
    """``gaitref args`` in this process (the CLI's entry point, exactly as the command runs it); its exit code."""
    from gaitref_cli.main import main

    try:
        main([str(a) for a in args])
    except SystemExit as e:
        return e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
    return 0


@pytest.fixture
def run_gaitref(capfd):
    """Run ``gaitref`` in process, capturing file descriptors 1 and 2 (so output that C++ libraries write
    there is seen too): returns a CompletedProcess. Fresh interpreters are kept for the signal tests."""

    def run(args: list) -> subprocess.CompletedProcess:
        capfd.readouterr()
        code = _main(args)
        out, err = capfd.readouterr()
        return subprocess.CompletedProcess(args, code, out, err)

    return run


def start_gaitref(args: list) -> subprocess.Popen:
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    return subprocess.Popen([*GAITREF, *map(str, args)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=env)


# -- reference files -------------------------------------------------------------------------------------

def rewrite(src: Path, dest: Path, *, meta_edit=None, arrays_edit=None, rehash: bool = True) -> Path:
    """Copy a reference with edited metadata / arrays, its content hash recomputed (a *crafted* file)."""
    with np.load(src, allow_pickle=False) as z:
        data = {k: z[k] for k in z.files}
    meta = json.loads(str(data.pop("meta")))
    if arrays_edit:
        arrays_edit(data)
    if meta_edit:
        meta_edit(meta)
    if rehash:
        meta["content_hash"] = reference.content_hash(data, meta)
    np.savez(dest, meta=np.array(json.dumps(meta)), **data)
    return dest


CRAFTED_META = {
    "robot as a string": lambda m: m.__setitem__("robot", "mos"),
    "no ik": lambda m: m.pop("ik"),
    "dt zero": lambda m: m.__setitem__("dt", 0),
    "dt a string": lambda m: m.__setitem__("dt", "0.02"),
    "imitated joint unknown": lambda m: m["imitated_joints"].append("tail"),
    "steady cycle past the end": lambda m: m.__setitem__("steady_cycle", [60, 10_000]),
    "steady cycle reversed": lambda m: m.__setitem__("steady_cycle", [60, 30]),
    "steady cycle floats": lambda m: m.__setitem__("steady_cycle", [30.0, 60.0]),
    "ik residual a string": lambda m: m["ik"].__setitem__("residual_max", "small"),
    "ik joint unknown": lambda m: m["ik"].__setitem__("speed_ratio_joint", "tail"),
    "gait cycles a string": lambda m: m["gait"].__setitem__("cycles", "3"),
    "gait unknown key": lambda m: m["gait"].__setitem__("colour", 1),
    "format version true": lambda m: m.__setitem__("format_version", True),
    "joint names repeated": lambda m: m["joint_names"].__setitem__(1, m["joint_names"][0]),
    "meta a list": lambda m: (m.clear(), m.__setitem__("format_version", 1)),
}


@pytest.mark.parametrize("case", sorted(CRAFTED_META))
def test_crafted_metadata_is_rejected_before_use(tmp_path, ref_file, case):
    """Metadata of the wrong type, range or cross-reference is a ReferenceFileError, even with a valid hash."""
    bad = rewrite(ref_file, tmp_path / "bad.npz", meta_edit=CRAFTED_META[case])
    with pytest.raises(ReferenceFileError):
        reference.load(bad)


def test_fields_added_by_a_later_version_are_ignored(tmp_path, ref_file):
    """The versioning policy: an extra metadata key or array does not make a v1 file unreadable."""
    def add_array(d):
        d["future_array"] = np.zeros(3)

    extra = rewrite(ref_file, tmp_path / "extra.npz", meta_edit=lambda m: m.__setitem__("future", {"x": 1}),
                    arrays_edit=add_array)
    assert reference.load(extra).meta["future"] == {"x": 1}


def test_crafted_metadata_gives_one_line_error_in_info_and_check(run_gaitref, tmp_path, ref_file):
    """`info` and `check` on crafted metadata: exit 2, one line, no traceback (was: info fine, check crashed)."""
    bad = rewrite(ref_file, tmp_path / "bad.npz", meta_edit=CRAFTED_META["steady cycle past the end"])
    for cmd in (["info", bad], ["check", bad, "--duration", "1"]):
        res = run_gaitref(cmd)
        assert_one_line_error(res.returncode, res.stderr, match="steady_cycle")


def test_absurd_shape_header_is_refused_without_allocating(tmp_path, ref_file):
    """An array header declaring 10^12 elements is refused from the header (no MemoryError)."""
    bad = tmp_path / "huge.npz"
    shutil.copy(ref_file, bad)
    header = {"descr": "<f8", "fortran_order": False, "shape": (10**12,)}
    import io

    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(buf, header)
    with zipfile.ZipFile(ref_file) as zin, zipfile.ZipFile(bad, "w") as zout:
        for item in zin.namelist():
            data = buf.getvalue() + b"\0" * 64 if item == "time.npy" else zin.read(item)
            zout.writestr(item, data)
    with pytest.raises(ReferenceFileError, match="declares shape"):
        reference.load(bad)


def test_object_arrays_are_never_unpickled(tmp_path, ref_file):
    """A member holding pickled objects is refused before numpy would unpickle it."""
    bad = tmp_path / "pickled.npz"
    with np.load(ref_file, allow_pickle=False) as z:
        data = {k: z[k] for k in z.files}
    data["phase"] = np.array([object()] * 3, dtype=object)
    np.savez(bad, **data)
    with pytest.raises(ReferenceFileError, match="never unpickled"):
        reference.load(bad)


def test_bit_flips_and_truncation_never_escape_as_other_errors(tmp_path, ref_file):
    """200 random single-bit flips and 20 truncations: load raises ReferenceFileError or returns the same data."""
    raw = bytearray(ref_file.read_bytes())
    good = reference.load(ref_file)
    rng = np.random.default_rng(0)
    bad = tmp_path / "flip.npz"
    outcomes = {"rejected": 0, "unchanged": 0}
    for _ in range(200):
        b = bytearray(raw)
        i = int(rng.integers(len(b)))
        b[i] ^= 1 << int(rng.integers(8))
        bad.write_bytes(bytes(b))
        try:
            ref = reference.load(bad)
        except ReferenceFileError:
            outcomes["rejected"] += 1
            continue
        assert ref.meta == good.meta
        assert all(np.array_equal(ref.arrays[k], good.arrays[k]) for k in good.arrays)
        outcomes["unchanged"] += 1
    for cut in np.linspace(1, len(raw) - 1, 20).astype(int):
        bad.write_bytes(bytes(raw[:cut]))
        with pytest.raises(ReferenceFileError):
            reference.load(bad)
    assert outcomes["rejected"] > 150


def test_bit_flipped_compressed_data_is_one_line_in_the_cli(run_gaitref, tmp_path, ref_file):
    """A flip inside compressed data (a zlib or CRC error) gives exit 2 and one line, not a traceback."""
    raw = bytearray(ref_file.read_bytes())
    with zipfile.ZipFile(ref_file) as z:
        info = z.getinfo("joint_pos.npy")
    offset = info.header_offset + 30 + len(info.filename) + len(info.extra) + 40
    raw[offset] ^= 0x10
    bad = tmp_path / "flip.npz"
    bad.write_bytes(bytes(raw))
    res = run_gaitref(["info", bad])
    assert_one_line_error(res.returncode, res.stderr, match="flip.npz")


@pytest.mark.parametrize("option", ["--vx=1e308", "--swing-height=1e300", "--body-height=1e300",
                                    "--foot-spacing=1e300", "--period=1e9", "--cycles=100000000"])
def test_make_never_replaces_a_good_file_with_a_bad_one(run_gaitref, tmp_path, ref_file, option):
    """Absurd parameters: exit 2 and one line; the good file at --out is unchanged, no temporary remains."""
    out = tmp_path / "ref.npz"
    shutil.copy(ref_file, out)
    before = out.read_bytes()
    res = run_gaitref(["make", option, "--out", out])
    assert_one_line_error(res.returncode, res.stderr)
    assert out.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["ref.npz"]


def test_save_refuses_nan_arrays(tmp_path, mos_ref_04):
    """The writer runs the reader's validation: a NaN joint angle is never written."""
    arrays = {**mos_ref_04.arrays, "joint_pos": mos_ref_04.joint_pos.copy()}
    arrays["joint_pos"][5, 3] = np.nan
    bad = reference.Reference(arrays=arrays, meta=mos_ref_04.meta)
    with pytest.raises(ReferenceFileError, match="NaN"):
        reference.save(bad, tmp_path / "x.npz")
    assert not list(tmp_path.iterdir())


def test_absurd_command_reports_the_true_reachable_range(mos):
    """vx = 9 m/s (inside the sane bound) reports about +-0.55 m/s, not [0, 0]."""
    from gaitref.authoring.reference import reachable_range

    lo, hi = reachable_range(mos, GaitParams.for_robot(mos.spec.gait_defaults, vx=9.0), "vx")
    assert -0.7 < lo < -0.4 and 0.4 < hi < 0.7


@pytest.mark.parametrize("args, match", [
    (["make", "--vx", "1e20", "--out", "{tmp}/x.npz"], "vx must be <= 10"),
    (["make", "--out", "/proc/x.npz"], "/proc/x.npz"),
    (["make", "--out", "{tmp}/afile/x.npz"], "is a file, not a folder"),
    (["make", "--out", "{tmp}/x.txt"], "unsupported file type"),
    (["info", "{tmp}"], "is a folder"),
    (["plot", "{ref}", "--out", "{tmp}/x.txt"], "unsupported file type"),
    (["check", "{ref}", "--duration", "inf"], "duration"),
    (["check", "{ref}", "--duration", "1e9"], "duration must be <= 600"),
    (["check", "{ref}", "--cycles", "100000000"], "--cycles must be in"),
    (["check", "{ref}", "--duration", "nan"], "duration"),
    (["train", "{ref}", "--target", "nan,0,0", "--out", "{tmp}/run"], "--target"),
    (["train", "{ref}", "--hidden=-5", "--out", "{tmp}/run"], "--hidden"),
    (["train", "{ref}", "--hidden", "0", "--out", "{tmp}/run"], "--hidden"),
    (["train", "{ref}", "--seed=-1", "--out", "{tmp}/run"], "--seed"),
    (["train", "{ref}", "--entropy-coef", "nan", "--out", "{tmp}/run"], "--entropy-coef"),
    (["train", "{ref}", "--noise-final", "0.5", "--out", "{tmp}/run"], "only lowers the noise"),
    (["train", "{ref}", "--noise-final", "0.05", "--noise-decay", "4e6", "--out", "{tmp}/run"], "--noise-decay"),
    (["train", "{ref}", "--noise-final", "0.05", "--noise-decay", "4e6,1e6", "--out", "{tmp}/run"], "start < end"),
    (["train", "{ref}", "--envs", "10000000", "--out", "{tmp}/run"], "--envs"),
    (["train", "{ref}", "--episode-seconds", "0", "--out", "{tmp}/run"], "--episode-seconds"),
    (["train", "{ref}", "--out", "{tmp}/afile"], "is not empty"),
])
def test_bad_options_fail_before_any_work(run_gaitref, tmp_path, ref_file, args, match):
    """Bad options and paths: exit 2, one line naming the problem, and nothing created."""
    (tmp_path / "afile").write_text("x")
    args = [a.replace("{tmp}", str(tmp_path)).replace("{ref}", str(ref_file)) for a in args]
    res = run_gaitref(args)
    assert_one_line_error(res.returncode, res.stderr, match=match)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]


def test_check_refuses_a_bad_figure_type_before_writing_its_json(run_gaitref, tmp_path, ref_file):
    """--plot x.txt is refused up front: the JSON is not written either."""
    res = run_gaitref(["check", ref_file, "--json", tmp_path / "c.json", "--plot", tmp_path / "x.txt"])
    assert_one_line_error(res.returncode, res.stderr, match="unsupported file type")
    assert not list(tmp_path.iterdir())


# -- robot specs and URDFs ------------------------------------------------------------------------------

def test_spec_with_wrong_types_lists_every_problem_at_once(run_gaitref, tmp_path):
    """fall_height = "high", kp = "stiff" and an int where a list goes: one error naming all three."""
    from gaitref.robot import ROBOTS_DIR

    text = (ROBOTS_DIR / "mos" / "mos.toml").read_text()
    text = text.replace("fall_height = 0.33", 'fall_height = "high"').replace("kp = 40.0", 'kp = "stiff"', 1)
    text = text.replace('left = ["left_hip_roll"', 'left = 3\nxleft = ["left_hip_roll"', 1)
    spec = tmp_path / "bad.toml"
    spec.write_text(text.replace('urdf = "mos.urdf"', f'urdf = "{ROBOTS_DIR / "mos" / "mos.urdf"}"'))
    res = run_gaitref(["make", "--robot", spec, "--out", tmp_path / "x.npz"])
    assert_one_line_error(res.returncode, res.stderr)
    for word in ("fall_height", "kp must be a finite number", "[legs] left must be a list", "xleft"):
        assert word in res.stderr
    assert not (tmp_path / "x.npz").exists()


def test_garbage_urdf_is_one_line_without_urdfdom_output(run_gaitref, tmp_path):
    """A URDF that does not parse: exit 2 and exactly one line (urdfdom's own printing is captured)."""
    from gaitref.robot import ROBOTS_DIR

    (tmp_path / "bad.urdf").write_text("<robot name='x'><link name='a'/><joint name='j' type='revolute'>")
    text = (ROBOTS_DIR / "mos" / "mos.toml").read_text().replace('urdf = "mos.urdf"', 'urdf = "bad.urdf"')
    (tmp_path / "bad.toml").write_text(text)
    res = run_gaitref(["make", "--robot", tmp_path / "bad.toml", "--out", tmp_path / "x.npz"])
    assert_one_line_error(res.returncode, res.stderr, match="cannot load")


# -- checkpoints and runs -------------------------------------------------------------------------------

class _Evil:
    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


def test_resume_never_unpickles_a_crafted_checkpoint(run_gaitref, tmp_path, tiny_run, ref_file):
    """A crafted model_99.pt that would run code is skipped (named in a message); resume uses model_2."""
    import pickle

    run = copy_run(tiny_run.path, tmp_path)
    marker = tmp_path / "pwned"
    (run / "checkpoints" / "model_99.pt").write_bytes(pickle.dumps({"iter": _Evil(marker)}))
    res = run_gaitref(["train", ref_file, "--resume", run, "--iterations", "1"])
    assert res.returncode == 0, res.stderr
    assert not marker.exists()
    assert "skipped model_99.pt" in res.stderr and "resuming from model_2.pt" in res.stderr
    rows = list(csv.DictReader((run / "progress.csv").open()))
    assert [int(r["iteration"]) for r in rows] == [0, 1, 2, 3]


def test_eval_reads_no_pickle_and_ignores_a_corrupt_export(run_gaitref, tmp_path, tiny_run):
    """eval loads the checkpoint with weights_only: a garbage policy.pt and a crafted pickle change nothing."""
    import pickle

    run = copy_run(tiny_run.path, tmp_path)
    marker = tmp_path / "pwned"
    (run / "policy.pt").write_bytes(b"garbage")
    (run / "checkpoints" / "model_7.pt").write_bytes(pickle.dumps(_Evil(marker)))
    (run / "checkpoints" / "model_best.pt").write_bytes(b"not a checkpoint name")
    res = run_gaitref(["eval", run, "--seconds", "0.5"])
    assert res.returncode == 0, res.stderr
    assert "velocity" in res.stdout and not marker.exists()


def test_eval_writes_its_json_before_printing_so_a_closed_pipe_loses_no_figures(tmp_path, tiny_run):
    """`gaitref eval RUN --json F | head -0`: the reader is gone before the first line, and F is still written."""
    out = tmp_path / "eval.json"
    proc = subprocess.Popen([sys.executable, "-m", "gaitref_cli.main", "eval", str(tiny_run.path), "--seconds", "0.2",
                             "--envs", "2", "--json", str(out)], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    proc.stdout.close()  # the reader exits at once
    proc.wait(timeout=300)
    assert json.loads(out.read_text())["envs"] == 2


def test_truncated_newest_checkpoint_falls_back_to_the_previous(run_gaitref, tmp_path, tiny_run, ref_file):
    """A checkpoint cut short (a kill during a non-atomic write) is skipped; the previous one resumes."""
    run = copy_run(tiny_run.path, tmp_path)
    ck = run / "checkpoints" / "model_2.pt"
    ck.write_bytes(ck.read_bytes()[: ck.stat().st_size // 2])
    res = run_gaitref(["train", ref_file, "--resume", run, "--iterations", "1"])
    assert res.returncode == 0, res.stderr
    assert "skipped model_2.pt" in res.stderr and "resuming from model_1.pt" in res.stderr
    rows = list(csv.DictReader((run / "progress.csv").open()))
    assert [int(r["iteration"]) for r in rows] == [0, 1, 2]


def test_checkpoint_write_is_atomic(tmp_path, monkeypatch):
    """A failure inside torch.save leaves no model_N.pt and no temporary."""
    import torch

    from rl.runs.folder import save_checkpoint

    (tmp_path / "checkpoints").mkdir()

    def boom(obj, f, *a, **k):
        f.write(b"partial")
        raise OSError("killed")

    monkeypatch.setattr(torch, "save", boom)
    with pytest.raises(Exception, match="killed"):
        save_checkpoint({"actor_state_dict": {}}, 4, tmp_path)
    assert list((tmp_path / "checkpoints").iterdir()) == []


@pytest.mark.parametrize("damage, match", [
    (lambda run: (run / "config.json").write_text('{"reference_path": null}'), "no 'train' section"),
    (lambda run: (run / "config.json").write_text("{not json"), "cannot read"),
    (lambda run: (run / "config.json").write_text('{"train": {"seed": "x"}}'), "--seed"),
])
def test_damaged_run_config_is_one_line(run_gaitref, tmp_path, tiny_run, ref_file, damage, match):
    """A config.json without its train section, not JSON, or with bad types: exit 2 for eval and resume."""
    run = copy_run(tiny_run.path, tmp_path)
    damage(run)
    for cmd in (["eval", run, "--seconds", "1", "--ref", ref_file], ["train", ref_file, "--resume", run]):
        res = run_gaitref(cmd)
        assert_one_line_error(res.returncode, res.stderr, match=match)


@pytest.mark.parametrize("args, match", [
    (["eval", "{run}", "--seconds", "nan"], "--seconds"),
    (["eval", "{run}", "--seconds", "inf"], "--seconds"),
    (["train", "{ref}", "--resume", "{run}", "--iterations", "-1"], "--iterations"),
    (["train", "{ref}", "--resume", "{run}", "--iterations", "0"], "--iterations"),
])
def test_bad_run_options_are_one_line(run_gaitref, tiny_run, ref_file, args, match):
    """eval --seconds nan|inf and resume --iterations -1|0: exit 2 with one line."""
    args = [a.replace("{run}", str(tiny_run.path)).replace("{ref}", str(ref_file)) for a in args]
    res = run_gaitref(args)
    assert_one_line_error(res.returncode, res.stderr, match=match)


def test_garbage_progress_csv_in_plot_run(run_gaitref, tmp_path, tiny_run):
    """plot-run on a garbage or non-numeric progress.csv: exit 2 with one line."""
    run = copy_run(tiny_run.path, tmp_path)
    for text in ("\x00\x01garbage", "iteration,performance\n1,2\n", (run / "progress.csv").read_text() + "x,y\n"):
        (run / "progress.csv").write_text(text)
        res = run_gaitref(["plot-run", run, "--out", tmp_path / "c.png"])
        assert_one_line_error(res.returncode, res.stderr, match="progress.csv")
    assert not (tmp_path / "c.png").exists()


# -- signals at random moments ---------------------------------------------------------------------------

def _interrupt(proc: subprocess.Popen, delay: float) -> tuple[int, str]:
    time.sleep(delay)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    return proc.returncode, err


@pytest.mark.slow
def test_ctrl_c_during_make_exits_130_and_keeps_the_old_file(tmp_path, ref_file):
    """SIGINT at random moments of make: exit 130 with one line (or 0 if it finished); --out is never partial.

    The moments start at 0.2 s: before gaitref's first line runs, Python's own start-up (about 50 ms
    here) answers a SIGINT with its traceback, as it does for any program."""
    out = tmp_path / "ref.npz"
    shutil.copy(ref_file, out)
    before = out.read_bytes()
    rng = np.random.default_rng(1)
    codes = []
    for delay in rng.uniform(0.2, 1.5, size=5):
        code, err = _interrupt(start_gaitref(["make", "--vx", "0.3", "--cycles", "300", "--out", out]), delay)
        codes.append(code)
        assert code in (0, 130), err
        if code == 130:
            assert_one_line_error(code, err, 130, match="interrupted")
            assert out.read_bytes() == before
        else:
            reference.load(out)
            before = out.read_bytes()
        assert [p.name for p in tmp_path.iterdir()] == ["ref.npz"]
    assert 130 in codes


@pytest.mark.slow
def test_ctrl_c_and_sigterm_during_check_leave_no_partial_output(tmp_path, ref_file):
    """SIGINT or SIGTERM during a long check: exit 130, one line, no JSON or figure written. The signal lands
    halfway through the same check run uninterrupted first (2 s in all on 2026-12-24 evening's machine, where a
    fixed 2.5 s came after its end)."""
    whole, out = tmp_path / "whole", tmp_path / "out"
    whole.mkdir()
    out.mkdir()
    argv = ["check", ref_file, "--duration", "600"]
    t0 = time.monotonic()
    first = start_gaitref([*argv, "--json", whole / "c.json", "--plot", whole / "c.png"])
    first.communicate(timeout=300)
    half_s = max(0.6, 0.5 * (time.monotonic() - t0))
    for sig in (signal.SIGINT, signal.SIGTERM):
        proc = start_gaitref([*argv, "--json", out / "c.json", "--plot", out / "c.png"])
        time.sleep(half_s)
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=60)
        assert_one_line_error(proc.returncode, err, 130, match="interrupted")
        assert not list(out.iterdir())


@pytest.mark.slow
def test_ctrl_c_during_train_set_up_leaves_no_run_folder(run_gaitref, tmp_path, ref_file):
    """SIGINT before the first iteration completes: exit 130, no run folder, and the same command then works.

    The first iteration is made long (8 robots x 2000 steps, several seconds here) and the signal is sent as
    soon as config.json exists (written just before it starts), so it lands inside it: one outcome only."""
    run = tmp_path / "run"
    slow = ["--envs", "8", "--steps", "2000", "--hidden", "8,8"]
    proc = start_gaitref(["train", ref_file, "--iterations", "1", "--out", run, *slow])
    deadline = time.time() + 60
    while not (run / "config.json").exists() and proc.poll() is None and time.time() < deadline:
        time.sleep(0.005)
    code, err = _interrupt(proc, 0.0)
    assert_one_line_error(code, err, 130, match="interrupted")
    assert not run.exists()
    res = run_gaitref(["train", ref_file, "--iterations", "1", "--out", run, *TINY])
    assert res.returncode == 0, res.stderr
    assert (run / "policy.onnx").exists()


@pytest.mark.slow
def test_ctrl_c_mid_training_loses_no_iteration(run_gaitref, tmp_path, ref_file):
    """SIGINT after a few iterations: exit 130; the checkpoint holds the last completed iteration and the
    resumed progress.csv counts 0, 1, 2, ... without a gap or a repeat."""
    run = tmp_path / "run"
    proc = start_gaitref(["train", ref_file, "--iterations", "10000", "--out", run, "--save-interval", "1000",
                          *TINY[:-2]])
    deadline = time.time() + 90
    while time.time() < deadline and proc.poll() is None:
        p = run / "progress.csv"
        if p.exists() and len(p.read_text().splitlines()) >= 4:
            break
        time.sleep(0.02)
    code, err = _interrupt(proc, 0.0)
    assert_one_line_error(code, err, 130, match="--resume")
    from rl.runs.folder import checkpoints

    (last, _), *_ = checkpoints(run)
    rows = [int(r["iteration"]) for r in csv.DictReader((run / "progress.csv").open())]
    assert rows == list(range(last + 1))
    res = run_gaitref(["train", ref_file, "--resume", run, "--iterations", "2"])
    assert res.returncode == 0, res.stderr
    rows = [int(r["iteration"]) for r in csv.DictReader((run / "progress.csv").open())]
    assert rows == list(range(last + 3))


def test_report_json_is_strict_json_with_null_for_figures_not_measured(tmp_path):
    """NaN (e.g. an asymmetry index when no robot stepped) is written as null, never as NaN (not JSON)."""
    import math

    from gaitref.atomic import json_text, write_json_atomic

    def refuse(name):
        raise ValueError(name)

    obj = {"a": math.nan, "b": [1.0, math.inf, -math.inf, (2, math.nan)], "c": {"d": 0.5, "e": "x"}, "f": 3}
    assert json.loads(json_text(obj), parse_constant=refuse) == {
        "a": None, "b": [1.0, None, None, [2, None]], "c": {"d": 0.5, "e": "x"}, "f": 3}
    path = write_json_atomic(tmp_path / "r.json", obj)
    assert json.loads(path.read_text(), parse_constant=refuse)["a"] is None


_INTERRUPTED_COMMAND = '''
import ctypes, os, signal, sys
import gaitref_cli.main as cli

def interrupted_inside_nested_code(argv):
    """What MuJoCo's and Boost.Python's bindings do on import: Python code run by PyRun_String,
    here cut short by a Ctrl-C. CPython then remembers an "unhandled" KeyboardInterrupt."""
    run = ctypes.pythonapi.PyRun_String
    run.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.py_object, ctypes.py_object]
    run.restype = ctypes.py_object
    code = b"import os, signal\\nos.kill(os.getpid(), signal.SIGINT)\\nfor _ in range(10**7): pass\\n"
    run(code, 257, {}, {})  # 257: Py_file_input

def interrupt_turned_into_an_import_error(argv):
    """What a C extension's import does when a Ctrl-C cuts it short: numpy reports an ImportError."""
    try:
        os.kill(os.getpid(), signal.SIGINT)
        for _ in range(10**7):
            pass
    except KeyboardInterrupt:
        raise ImportError("numpy._core.multiarray failed to import") from None

cli._invoke = globals()[sys.argv[1]]
cli.main()
'''


@pytest.mark.slow
@pytest.mark.parametrize("how", ["interrupted_inside_nested_code", "interrupt_turned_into_an_import_error"])
def test_ctrl_c_that_an_extension_mishandles_still_exits_130_with_one_line(tmp_path, how):
    """A Ctrl-C inside an extension's code: exit 130 with one line, not -2 or an internal error.

    Inside code that an extension runs through PyRun_String, CPython, run as ``python -m`` (as these
    tests run gaitref), would kill itself with SIGINT on the way out (exit -2) after gaitref had
    handled the interrupt and printed its line; inside an extension's import, the interrupt may come
    back as an ImportError, which is the interrupt's doing, not a bug."""
    (tmp_path / "interrupted_command.py").write_text(_INTERRUPTED_COMMAND)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")])}
    res = subprocess.run([sys.executable, "-m", "interrupted_command", how], capture_output=True, text=True,
                         timeout=60, env=env)
    assert_one_line_error(res.returncode, res.stderr, 130, match="interrupted")


def test_interrupts_held_delivers_a_signal_once_the_body_is_done():
    """What training builds its TensorBoard writer under: a SIGINT meanwhile waits for the body to finish."""
    from gaitref.atomic import interrupts_held

    finished = []
    # Ctrl-C's own handler, whatever an earlier test left; the signal raised in this (the main) thread, so
    # that no other thread of the process (torch's) takes it
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            with interrupts_held():
                signal.raise_signal(signal.SIGINT)
                time.sleep(0.05)  # a signal not held would interrupt this
                finished.append(True)
    finally:
        signal.signal(signal.SIGINT, previous)
    assert finished == [True]
