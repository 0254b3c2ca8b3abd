"""Command-box training (rl.env.commands, the env on a gait library, rl.evaluation.box, `train --commands`)."""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch

from gaitref.authoring import library as L
from gaitref.errors import ConfigError
from rl.config import EnvConfig
from rl.env.commands import CommandBox, check_box, parse_box
from rl.env.mimic import MimicEnv

ROOT = Path(__file__).resolve().parents[1]
BOX = ((-0.2, 0.2), (-0.1, 0.1), (-0.5, 0.5))


@pytest.fixture(scope="module")
def lib(mos):
    return L.build_library(mos, L.parse_grid("vx=-0.2:0.6:0.2,vy=-0.1:0.1:0.1,wz=-0.5:0.5:0.5"), workers=1)


@pytest.fixture(scope="module")
def lib_file(lib, tmp_path_factory):
    return L.save(lib, tmp_path_factory.mktemp("lib") / "lib.npz")


def box_env(mos, lib, n=24, **kw) -> MimicEnv:
    cfg = EnvConfig(num_envs=n, commands=BOX, target=(0.1, 0.0, 0.0), action_offset="reference", **kw)
    return MimicEnv(mos, lib, cfg, seed=3)


def test_parse_box():
    assert parse_box("vx=-0.3:0.5,vy=-0.15:0.15,wz=-0.8:0.8") == ((-0.3, 0.5), (-0.15, 0.15), (-0.8, 0.8))
    assert parse_box("vx=0.2") == ((0.2, 0.2), (0.0, 0.0), (0.0, 0.0))
    for bad, match in (("", "at least one"), ("vx=1:0", "lo <= hi"), ("vz=0:1", "axis=lo:hi"), ("vx=a", "numbers"),
                       ("vx=0:1,vx=0:2", "twice")):
        with pytest.raises(ConfigError, match=match):
            parse_box(bad)


def test_beyond_the_reachable_box_commands_imitate_its_edge_and_beyond_the_grid_is_refused(lib):
    assert check_box(BOX, lib) is None
    with pytest.raises(ConfigError, match="exceeds the library's wz range"):
        check_box(((0, 0.2), (0, 0), (-1.0, 0.0)), lib)
    note = check_box(((0.0, 0.55), (0, 0), (0, 0)), lib)  # vx 0.6 is out of MOS's reach: the box ends at 0.4
    assert "vx in [+0, +0.55]" in note and "reachable box (vx in [-0.2, +0.4]" in note
    np.testing.assert_array_equal(lib.reference_commands(np.array([[0.55, 0.05, -0.6]])), [[0.4, 0.05, -0.5]])
    box = CommandBox(lib, ((0.0, 0.55), (0, 0), (0, 0)), zero_fraction=0.0)
    np.testing.assert_array_equal(box.cycles(np.array([[0.5, 0, 0]])).joint_pos[0], lib.at(0.4).joint_pos)


def _straight_only_at_04(lib):
    """``lib`` with vx 0.6 unreachable and vx 0.4 reachable only at vy 0: the reachable box ends at vx 0.2,
    the grid reaches vx 0.4 straight ahead (with any wz)."""
    ok = lib.reachable.copy()
    ok[4] = False
    ok[3] = False
    ok[3, 1] = True
    return replace(lib, reachable=ok)


def test_the_grid_reach_serves_commands_beyond_the_box_with_the_grids_own_references(lib):
    wide = _straight_only_at_04(lib)
    assert wide.reachable_box() == {"vx": (-0.2, 0.2), "vy": (-0.1, 0.1), "wz": (-0.5, 0.5)}
    cmds = np.array([[0.4, 0.0, 0.5], [0.3, 0.0, -0.2], [0.3, 0.05, 0.0], [0.6, 0.0, 0.0], [0.5, 0.1, 0.0],
                     [-0.3, 0.0, 0.0], [0.1, -0.05, 0.3]])
    box = wide.reference_commands(cmds)
    np.testing.assert_array_equal(box, np.clip(cmds, [-0.2, -0.1, -0.5], [0.2, 0.1, 0.5]))
    grid = wide.reference_commands(cmds, reach="grid")
    np.testing.assert_allclose(grid, [[0.4, 0.0, 0.5], [0.3, 0.0, -0.2], [0.2, 0.05, 0.0], [0.4, 0.0, 0.0],
                                      [0.2, 0.1, 0.0], [-0.2, 0.0, 0.0], [0.1, -0.05, 0.3]], atol=1e-3)
    assert wide.blendable(grid).all() and not wide.blendable(cmds[[2, 3, 4, 5]]).any()
    # each on the segment from the box's edge to its command, and never past the command
    t = np.linalg.norm(grid - box, axis=1) / np.maximum(np.linalg.norm(cmds - box, axis=1), 1e-12)
    np.testing.assert_allclose(np.cross(grid - box, cmds - box), 0.0, atol=1e-12)
    assert np.all((t >= 0) & (t <= 1 + 1e-12))
    with pytest.raises(L.LibraryError, match="unknown reach 'far'"):
        wide.reference_commands(cmds, reach="far")
    cyc = CommandBox(wide, ((0.0, 0.4), (0, 0), (0, 0)), zero_fraction=0.0, library_reach="grid")
    np.testing.assert_array_equal(cyc.cycles(np.array([[0.4, 0, 0]])).joint_pos[0], lib.at(0.4).joint_pos)
    note = check_box(((0.0, 0.4), (0, 0), (0, 0)), wide, "grid")
    assert "reachable box (vx in [-0.2, +0.2]" in note and "--reach grid" in note


def test_sampling_stays_in_the_box_with_a_share_of_zero_commands(lib):
    box = CommandBox(lib, BOX, zero_fraction=0.25)
    c = box.sample(np.random.default_rng(0), 4000)
    lo, hi = np.array([b[0] for b in BOX]), np.array([b[1] for b in BOX])
    assert np.all(c >= lo) and np.all(c <= hi)
    zero = np.all(c == 0, axis=1).mean()
    assert 0.2 < zero < 0.3
    assert np.std(c[~np.all(c == 0, axis=1)], axis=0) == pytest.approx((hi - lo) / np.sqrt(12), rel=0.1)


@pytest.mark.parametrize("sampling", ["uniform", "focus"])
def test_edges_put_their_share_of_each_axis_on_its_nearest_bound(lib, sampling):
    """Per axis the box spans, about ``edges`` of the draws lie on a bound, the one on the drawn value's side (the
    rest as without edges); an axis the box fixes, and the zero commands' share, stay as they are."""
    box3 = ((-0.2, 0.2), (0.05, 0.05), (-0.5, 0.5))
    rng = np.random.default_rng(1)
    plain = CommandBox(lib, box3, zero_fraction=0.0, sampling=sampling).sample(rng, 20000)
    assert not np.isin(plain[:, [0, 2]], [-0.2, 0.2, -0.5, 0.5]).any()
    c = CommandBox(lib, box3, zero_fraction=0.0, sampling=sampling, edges=0.4).sample(np.random.default_rng(1), 20000)
    lo, hi = np.array([b[0] for b in box3]), np.array([b[1] for b in box3])
    assert np.all(c >= lo) and np.all(c <= hi) and np.all(c[:, 1] == 0.05)
    for k in (0, 2):
        on_lo, on_hi = c[:, k] == lo[k], c[:, k] == hi[k]
        assert (on_lo | on_hi).mean() == pytest.approx(0.4, abs=0.02)
        assert on_lo.mean() == pytest.approx(on_hi.mean(), abs=0.03)  # the nearest bound: each side's half
        inside = ~(on_lo | on_hi)
        assert np.std(c[inside, k]) == pytest.approx((hi[k] - lo[k]) / np.sqrt(12), rel=0.1)
    corners = np.isin(c[:, 0], [-0.2, 0.2]) & np.isin(c[:, 2], [-0.5, 0.5])
    assert corners.mean() == pytest.approx(0.16, abs=0.02)  # the axes independently
    zero = CommandBox(lib, BOX, zero_fraction=0.25, sampling=sampling, edges=1.0).sample(rng, 4000)
    moving = ~np.all(zero == 0, axis=1)
    assert 0.2 < 1 - moving.mean() < 0.3 and np.all(np.abs(zero[moving]) == [b[1] for b in BOX])


def test_the_training_option_reaches_the_environments_draws(mos, lib):
    """--command-edges (TrainOptions.command_edges) sets EnvConfig.command_edges, and the environment draws by it."""
    from rl.presets import TrainOptions, build_config

    cfg = build_config("default", TrainOptions(commands=BOX, target=(0.1, 0.0, 0.0), command_edges=1.0))
    assert cfg.env.command_edges == 1.0 and build_config("default").env.command_edges == 0.0
    env = box_env(mos, lib, command_edges=1.0)
    moving = env.commands[~np.all(env.commands == 0, axis=1)]
    assert len(moving) and np.all(np.abs(moving) == [b[1] for b in BOX])


def test_cycles_are_the_library_blend_with_heading_frame_velocities(lib):
    box = CommandBox(lib, BOX, zero_fraction=0.0)
    cmds = np.array([[0.2, 0.0, 0.0], [0.1, 0.05, -0.3]])
    cyc = box.cycles(cmds)
    np.testing.assert_array_equal(cyc.joint_pos[0], lib.cycles["joint_pos"][2, 1, 1])
    np.testing.assert_allclose(cyc.joint_pos[1], lib.at(0.1, 0.05, -0.3).joint_pos)
    np.testing.assert_allclose(cyc.base_lin_vel[0], lib.cycles["base_lin_vel"][2, 1, 1], atol=1e-12)  # no yaw
    # turning: the heading-frame forward velocity stays near the commanded vx all cycle long
    assert np.mean(cyc.base_lin_vel[1, :, 0]) == pytest.approx(0.1, abs=0.02)
    assert cyc.base_z.shape == (2, lib.frames) and cyc.foot_z.shape == (2, lib.frames, 2)


def test_each_environment_imitates_the_cycle_of_its_own_command(mos, lib):
    env = box_env(mos, lib)
    cmds = env.commands.copy()
    assert len({tuple(c) for c in cmds}) > 10  # drawn per environment
    frames = env.phase_index()
    want = np.array([lib.at(*c).joint_pos[f] for c, f in zip(cmds, frames, strict=True)])
    np.testing.assert_allclose(env.ref_q(frames), want, atol=1e-12)
    # reference state initialisation: each robot starts in its own cycle's joint positions
    np.testing.assert_allclose(env._qpos[:, env.index.qpos], want, atol=1e-12)
    obs = env.get_observations()["policy"].numpy()
    sl = slice(6, 9)  # base_ang_vel (3), projected_gravity (3), then the command
    assert [n for n, _ in env.layout.actor][:3] == ["base_ang_vel", "projected_gravity", "command"]
    np.testing.assert_allclose(obs[:, sl], cmds, atol=1e-6)


def test_commands_are_redrawn_every_few_seconds_and_held_for_evaluations(mos, lib):
    env = box_env(mos, lib, command_resample_s=0.1)  # 5 control steps
    first = env.commands.copy()
    zero = torch.zeros(env.num_envs, mos.nj)
    for _ in range(4):
        env.step(zero)
    survived = env.ep_len == 4
    np.testing.assert_array_equal(env.commands[survived], first[survived])
    env.step(zero)
    changed = np.any(env.commands != first, axis=1)
    assert changed[env.ep_len == 5].all()
    env.hold_commands(np.array([0.1, 0.0, 0.2]))
    for _ in range(30):  # through resets too
        env.step(zero)
    assert np.all(env.commands == [0.1, 0.0, 0.2]) and env.command.tolist() == [0.1, 0.0, 0.2]
    np.testing.assert_allclose(env.ref_q(env.phase_index()),
                               lib.at(0.1, 0.0, 0.2).joint_pos[env.phase_index()], atol=1e-12)
    s = env.quantities()
    assert s.command.shape == (env.num_envs, 3)


def test_a_library_needs_a_box_and_a_box_needs_a_library(mos, lib, mos_ref_04):
    with pytest.raises(ConfigError, match="command box"):
        MimicEnv(mos, lib, EnvConfig(num_envs=4), seed=0)
    with pytest.raises(ConfigError, match="command box"):
        MimicEnv(mos, mos_ref_04, EnvConfig(num_envs=4, commands=BOX, target=(0.1, 0, 0)), seed=0)
    with pytest.raises(ConfigError, match="outside the command box"):
        EnvConfig(commands=BOX, target=(0.4, 0, 0))


def test_schedule_and_map_evaluations_report_every_segment_and_point(mos, lib):
    from gaitref.deploy.schedule import Segment
    from rl.evaluation.box import HeldCommands, command_grid, evaluate_map, evaluate_schedule

    env = box_env(mos, lib, n=4)
    env = MimicEnv(mos, lib, replace(env.cfg, episode_s=3.0), seed=0)

    def policy(obs):
        return torch.zeros(obs["policy"].shape[0], mos.nj)  # play the reference

    sched = [Segment(0.6, (0.0, 0.0, 0.0)), Segment(0.8, (0.2, 0.0, 0.0)), Segment(0.6, (0.0, 0.1, -0.5))]
    rep = evaluate_schedule(env, policy, sched)
    assert [s.command for s in rep.segments] == [[0, 0, 0], [0.2, 0, 0], [0, 0.1, -0.5]]
    assert [s.start_s for s in rep.segments] == pytest.approx([0.0, 0.6, 1.4])
    assert len(rep.trace_time_s) == 100 and rep.trace_command[40] == [0.2, 0.0, 0.0]
    assert 0 <= rep.falls <= 4 and rep.tracks is (not rep.failed_checks)
    grid = command_grid(BOX, (3, 1, 2))
    assert grid.shape == (6, 3) and set(grid[:, 1]) == {-0.1}
    menv = MimicEnv(mos, lib, replace(env.cfg, num_envs=12, episode_s=3.0), seed=0)
    m = evaluate_map(menv, policy, grid, seconds=1.0, settle_s=0.5)
    assert m.robots_per_point == 2 and len(m.achieved) == 6 and all(0 <= f <= 2 for f in m.falls)
    np.testing.assert_array_equal(menv.commands, np.repeat(grid, 2, axis=0))
    with pytest.raises(ValueError, match="equal groups"):
        HeldCommands(menv, policy, grid[:5], seconds=1.0)
    run = HeldCommands(menv, policy, grid, seconds=1.0)
    modes = [torch.is_inference_mode_enabled() for _ in run]  # the caller's code between yields runs outside it
    assert len(modes) == int(round(1.0 / menv.dt)) and not any(modes)  # one yield per control step
    assert (~run.alive).reshape(6, 2).sum(1).tolist() == m.falls  # the map's roll-out, again from the same start


@pytest.mark.slow
def test_cli_trains_and_evaluates_a_command_box_run(tmp_path, lib_file, mos_ref_04, cli):
    from gaitref.authoring import reference

    run = tmp_path / "run"
    tiny = ["--envs", "16", "--steps", "4", "--hidden", "8,8", "--iterations", "2", "--eval-seconds", "0.5"]
    code, out, err = cli(["train", lib_file, "--commands", "vx=-0.2:0.2,wz=-0.5:0.5", "--target", "0.1,0,0",
                          "--select", "schedule", "--out", run, *tiny])
    assert code == 0, err
    chosen = json.loads((run / "selection.json").read_text())  # the later half of checkpoints 0, 1: just 1
    assert [c["iteration"] for c in chosen["candidates"]] == [1] and chosen["checkpoint"] == "model_1.pt"
    assert "checkpoint 1: score" in err and "exporting checkpoint 1" in err
    cfg = json.loads((run / "config.json").read_text())["train"]
    assert cfg["env"]["commands"] == [[-0.2, 0.2], [0.0, 0.0], [-0.5, 0.5]]
    assert cfg["env"]["rewards"]["performance"] == {"lin_vel": 0.375, "ang_vel": 0.125, "lin_vel_fine": 0.375,
                                                    "ang_vel_fine": 0.125}  # the box trains on fine tracking
    meta = json.loads((run / "policy.json").read_text())
    assert meta["library"]["commands"][0] == [-0.2, 0.2] and "reference_cycle_joint_pos" not in meta
    assert meta["library"]["reach"] == "box" and cfg["env"]["library_reach"] == "box"
    assert meta["checkpoint"] == {"iteration": 1, "selected_by": "schedule", "file": "model_1.pt",
                                  "averaged": []} and cfg["select"] == "schedule"
    sched = tmp_path / "s.toml"
    sched.write_text("[[segment]]\nseconds = 0.5\ncommand = [0.1, 0, 0]\n[[segment]]\nseconds = 0.5\n"
                     "command = [0, 0, 0.3]\n")
    code, out, err = cli(["eval", run, "--seconds", "0.5", "--schedule", sched, "--plot", tmp_path / "s.png",
                          "--json", tmp_path / "e.json"])
    assert code == 0, err
    rep = json.loads((tmp_path / "e.json").read_text())
    tracking = rep["schedule"]
    verdict = next(line for line in out.splitlines() if "TRACK" in line)  # after the walking verdict at the target
    assert verdict == ("TRACKS the schedule" if tracking["tracks"] else
                       "DOES NOT TRACK: " + "; ".join(tracking["failed_checks"]))
    assert "command (+0.10, +0.00, +0.00)" in out
    assert len(rep["schedule"]["segments"]) == 2 and rep["target"]["target"] == [0.1, 0.0, 0.0]
    assert (tmp_path / "s.png").stat().st_size > 10_000
    assert (run / "library.npz").is_file()  # the player needs it beside policy.json
    _evaluates_a_chosen_checkpoint(run, tmp_path)
    _splits_the_turn(run, tmp_path)
    _finds_the_envelope(run, tmp_path)
    _rates_the_falls(run, tmp_path)
    _selects_by_the_box(run)
    _selects_among_averages(run, tmp_path / "averaged")
    _measures_the_mirror_gap(run, tmp_path)
    code, out, err = cli(["play", run, "--schedule", sched, "--no-viewer", "--json", tmp_path / "p.json"])
    assert code == 0, err
    played = json.loads((tmp_path / "p.json").read_text())
    assert [s["command"] for s in played["segments"]] == [[0.1, 0.0, 0.0], [0.0, 0.0, 0.3]]
    _reads_the_library_reach(run)
    (run / "library.npz").unlink()
    code, _, err = cli(["play", run, "--seconds", "0.5", "--no-viewer"])
    assert code == 2 and "needs its gait library beside it" in err
    ref = reference.save(mos_ref_04, tmp_path / "ref.npz")
    for argv, match in (
        (["train", lib_file, "--out", tmp_path / "a", *tiny], "pass --commands"),
        (["train", ref, "--commands", "vx=0:0.2", "--out", tmp_path / "b", *tiny], "needs a gait library"),
        (["train", lib_file, "--commands", "vx=0:0.7", "--target", "0.1,0,0", "--out", tmp_path / "c", *tiny],
         "exceeds the library's vx range"),
        (["train", lib_file, "--commands", "vx=0:0.2", "--target", "0.4,0,0", "--out", tmp_path / "d", *tiny],
         "outside the command box"),
        (["train", ref, "--reach", "grid", "--out", tmp_path / "e", *tiny], "--reach goes with --commands"),
        (["train", lib_file, "--commands", "vx=0:0.2", "--target", "0.1,0,0", "--reach", "far", "--out",
          tmp_path / "f", *tiny], "library_reach must be one of box, grid"),
        (["train", lib_file, "--commands", "vx=0:0.2", "--target", "0.1,0,0", "--select-average", "3", "--out",
          tmp_path / "g", *tiny], "--select-average averages checkpoints among a selection's candidates"),
    ):
        code, _, err = cli(argv)
        assert code == 2 and match in err and len(err.strip().splitlines()) == 1, err


def _selects_by_the_box(run):
    """--select box's starts probe on a real run: every candidate is scored on the probe's starts, the same each
    time (deterministic), and its selection records the probe."""
    from gaitref.authoring.library import load_with_robot
    from rl.evaluation.selection import StartsProbe, select_checkpoint

    lib, robot = load_with_robot(run / "library.npz")
    probe = StartsProbe(commands=3, robots_per_command=2, draws=2, seconds=0.5)
    sel = select_checkpoint(robot, lib, run, mode="box", probe=probe)
    again = select_checkpoint(robot, lib, run, mode="box", probe=probe)
    assert [c.iteration for c in sel.candidates] == [1] and sel.iteration == 1 and sel.mode == "box"
    starts = sel.candidates[0].starts
    assert starts is not None and starts.starts == 12 and 0 <= starts.falls <= 12
    assert repr(starts) == repr(again.candidates[0].starts)  # repr: a gain without a command to judge it is nan
    assert sel.to_dict()["probe"]["robots_per_command"] == 2
    by_gains = select_checkpoint(robot, lib, run, mode="gains", probe=probe)
    assert repr(by_gains.candidates[0].starts) == repr(starts)
    assert by_gains.to_dict()["rank"].startswith("fewest robots fallen")
    out = run.parent / "heldout.json"  # bench/selection_heldout.py: the probe and the held-out map side by side
    p = subprocess.run([sys.executable, str(ROOT / "bench" / "selection_heldout.py"), str(run), "--seeds", "1",
                        "--robots", "1", "--probe-commands", "2", "--json", str(out)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    held = json.loads(out.read_text())
    (row,) = held["candidates"]
    assert held["picks"] == {"box": "model_1.pt", "gains": "model_1.pt"} and row["iteration"] == 1
    assert row["checkpoint"] == "model_1.pt" and row["averaged"] == [] and held["robots_started"] == 25
    assert row["meets"] == (row["within_bounds"] >= 60 and 0.9 <= row["vx_gain"] <= 1.1
                            and 0.9 <= row["wz_gain"] <= 1.1 and row["falls_in_reachable_box"] == 0)
    assert "--select gains picks model_1.pt" in p.stdout


def _measures_the_mirror_gap(run, tmp_path):
    """bench/mirror_gap.py on a real run: a gap per joint, non-negative, whose means it prints and records, and the
    map's yaw gain split by the turn's side (this box has no vy: the left and right turns are its only turns)."""
    out = tmp_path / "mirror_gap.json"
    p = subprocess.run([sys.executable, str(ROOT / "bench" / "mirror_gap.py"), str(run), "--seconds", "0.5",
                        "--json", str(out)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    d = json.loads(out.read_text())
    gaps = np.array(list(d["gap_per_joint"].values()))
    assert len(gaps) == 20 and np.all(gaps >= 0) and d["gap_all"] == pytest.approx(gaps.mean())
    assert f"{d['gap_all']:.4f} over all joints" in p.stdout
    for side in ("left", "right"):  # null where the tiny library reaches no turn of that side
        v = d[f"wz_gain_{side}"]
        assert v is None or v > 0
        assert f"{side} turns {'nan' if v is None else format(v, '.3f')}" in p.stdout
    p = subprocess.run([sys.executable, str(ROOT / "bench" / "mirror_gap.py"), str(run), "--seconds", "0.1"],
                       capture_output=True, text=True)
    assert p.returncode == 2 and "--seconds must be within" in p.stderr


def _selects_among_averages(run, copy):
    """--select-average on a real run (a copy, with a second later checkpoint: the first's actor moved): the
    average of the two is written, scored like a checkpoint, loads as one, and bench/box_fall_rate.py --exported
    finds it when selection.json names it."""
    import shutil

    from gaitref.atomic import write_json_atomic
    from gaitref.authoring.library import load_with_robot
    from rl.evaluation.selection import StartsProbe, select_checkpoint

    shutil.copytree(run, copy)
    first = torch.load(copy / "checkpoints" / "model_1.pt", weights_only=True)
    second = {**first, "iter": 2, "actor_state_dict": {k: v + 0.01 if k.startswith("mlp.") else v
                                                       for k, v in first["actor_state_dict"].items()}}
    torch.save(second, copy / "checkpoints" / "model_2.pt")
    lib, robot = load_with_robot(copy / "library.npz")
    probe = StartsProbe(commands=2, robots_per_command=2, draws=1, seconds=0.5)
    sel = select_checkpoint(robot, lib, copy, mode="box", probe=probe, average=2)
    assert [(c.checkpoint, c.averaged) for c in sel.candidates] == [
        ("model_1.pt", ()), ("model_2.pt", ()), ("average_1-2.pt", (1, 2))]
    avg = torch.load(copy / "checkpoints" / "average_1-2.pt", weights_only=True)
    assert avg["iter"] == 2 and avg["averaged_iterations"] == [1, 2]
    w = "mlp.0.weight"
    assert torch.allclose(avg["actor_state_dict"][w], first["actor_state_dict"][w] + 0.005, atol=1e-6)
    assert all(c.starts is not None and c.starts.starts == 4 for c in sel.candidates)
    write_json_atomic(copy / "selection.json", {**sel.to_dict(), "checkpoint": "average_1-2.pt", "iteration": 2})
    p = subprocess.run([sys.executable, str(ROOT / "bench" / "box_fall_rate.py"), str(copy), "--exported",
                        "--seeds", "1", "--robots", "1"], capture_output=True, text=True)
    assert p.returncode == 0 and "(average_1-2.pt)" in p.stdout, p.stderr
    write_json_atomic(copy / "selection.json", {**sel.to_dict(), "checkpoint": "../config.json"})
    p = subprocess.run([sys.executable, str(ROOT / "bench" / "box_fall_rate.py"), str(copy), "--exported"],
                       capture_output=True, text=True)
    assert p.returncode != 0 and "not a checkpoint file of the run" in p.stderr


def _reads_the_library_reach(run):
    """The player follows the reach that policy.json records (absent: the box, as before --reach)."""
    from gaitref.deploy.policy_file import read_policy_info
    from gaitref.errors import PlayerError

    path = run / "policy.json"
    kept = path.read_text()
    meta = json.loads(kept)
    assert read_policy_info(path).library_reach == "box"
    for reach in ("grid", None, "far"):
        if reach is None:
            meta["library"].pop("reach")
        else:
            meta["library"]["reach"] = reach
        path.write_text(json.dumps(meta))
        if reach == "far":
            with pytest.raises(PlayerError, match="library 'reach' must be one of box, grid"):
                read_policy_info(path)
        else:
            assert read_policy_info(path).library_reach == (reach or "box")
    path.write_text(kept)


def _splits_the_turn(run, tmp_path):
    """bench/box_turn.py: each command's foot yaw rate is its swing share plus its stance share, and the yaw
    joints' range in the library's cycle is larger for a turn than for walking straight."""
    out = tmp_path / "turn.json"
    p = subprocess.run([sys.executable, str(ROOT / "bench" / "box_turn.py"), str(run), "--commands",
                        "0.1,0,0;0,0,0.5", "--robots", "1", "--seconds", "1", "--settle", "0.5", "--json", str(out)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    rep = json.loads(out.read_text())
    assert rep["yaw_joints"] == ["left_knee_yaw", "right_knee_yaw"] and len(rep["commands"]) == 2
    for row in rep["commands"]:
        if row["falls"] == 0:
            assert row["foot_wz"] == pytest.approx(row["swing_wz"] + row["stance_wz"], abs=1e-9)
            assert row["yaw_target_range"] > 0.0
    straight, turn = rep["commands"]
    assert turn["yaw_joint_range_ref"] > straight["yaw_joint_range_ref"] + 0.05
    assert rep["with_noise"] is False
    for row in rep["commands"]:
        if row["falls"] == 0:
            assert row["wz_sway"] >= 0.0 and 0.0 <= row["fine_wz_kernel"] <= 1.0
            assert 0.0 <= row["fine_wz_kernel_at_mean"] <= 1.0
    # a window short enough that the tiny policy's robots are still up: the mean action and the sampled one
    short = []
    for noise in ([], ["--with-noise"]):
        p = subprocess.run([sys.executable, str(ROOT / "bench" / "box_turn.py"), str(run), "--commands", "0,0,0.5",
                            "--robots", "1", "--seconds", "0.3", "--settle", "0.1", *noise, "--json", str(out)],
                           capture_output=True, text=True)
        assert p.returncode == 0, p.stderr
        short.append(json.loads(out.read_text()))
    assert [s["with_noise"] for s in short] == [False, True]
    (mean_row,), (noisy_row,) = (s["commands"] for s in short)
    assert mean_row["falls"] == noisy_row["falls"] == 0
    assert mean_row["yaw_target_range"] > 0.0 and noisy_row["yaw_target_range"] != mean_row["yaw_target_range"]
    bad = subprocess.run([sys.executable, str(ROOT / "bench" / "box_turn.py"), str(run), "--commands", "0.1,0"],
                         capture_output=True, text=True)
    assert bad.returncode != 0 and "three numbers per command" in bad.stderr
    empty = subprocess.run([sys.executable, str(ROOT / "bench" / "box_turn.py"), str(tmp_path)],
                           capture_output=True, text=True)
    assert empty.returncode != 0 and "not a command-box run folder" in empty.stderr


def _bench_module(name: str):
    """The module of ``bench/<name>.py``, imported as the scripts run (``bench/`` on the path for its helpers)."""
    import importlib.util

    bench = str(ROOT / "bench")
    sys.path.insert(0, bench)
    try:
        spec = importlib.util.spec_from_file_location(name, ROOT / "bench" / f"{name}.py")
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
    finally:
        sys.path.remove(bench)
    return mod


def _finds_the_envelope(run, tmp_path):
    """bench/box_envelope.py: per command, each joint's share of time at its envelope is at most the share with
    some servo there; the swings' foot travel from the touch-downs (a synthetic gait: 0.1 m per swing, 2 /s)."""
    mod = _bench_module("box_envelope")
    run_lib = L.load(run / "library.npz")
    t = np.arange(200)
    contact = np.stack([(t // 25) % 2 == 0, (t // 25) % 2 == 1], axis=1)  # 25 steps of 0.02 s per stance
    foot_x = np.stack([0.1 * (t // 50), 0.1 * ((t + 25) // 50)], axis=1).astype(float)  # 0.1 m at each touch-down
    rate, travel, steps, step_travel = mod._steps(contact, foot_x, 0.02, 10)
    assert rate == pytest.approx(7 / 4.0) and travel == step_travel == pytest.approx(0.1)
    assert steps == pytest.approx(6 / 4.0)  # the right foot's first touch-down ends a swing begun before the window
    contact[10, 0] = False  # a stance foot's one-step chatter: a touch-down, not a step
    rate, travel, steps, step_travel = mod._steps(contact, foot_x, 0.02, 10)
    assert rate == pytest.approx(8 / 4.0) and steps == pytest.approx(6 / 4.0) and step_travel == pytest.approx(0.1)
    assert travel == pytest.approx(0.6 / 7)  # six swings of 0.1 m and the chatter's 0
    assert mod._steps(contact, foot_x, 0.02, 30)[2] == 0.0  # no swing is that long
    out = tmp_path / "envelope.json"
    p = subprocess.run([sys.executable, str(ROOT / "bench" / "box_envelope.py"), str(run), "--commands",
                        "0.1,0,0;-0.1,0,0", "--robots", "1", "--seconds", "0.6", "--settle", "0.1", "--json", str(out)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    rows = json.loads(out.read_text())["commands"]
    assert [r["command"] for r in rows] == [[0.1, 0.0, 0.0], [-0.1, 0.0, 0.0]]
    for row in rows:
        if row["falls"] == 0:
            shares = row["envelope_share"].values()
            assert all(0.0 <= s <= row["any_at_envelope"] + 1e-12 for s in shares) and row["any_at_envelope"] <= 1
            assert set(row["range_rad"]) == set(row["reference_range_rad"])
            # the library's cycle: one touch-down per foot per cycle, one stride of the commanded speed per cycle
            cycle_s = run_lib.frames * run_lib.dt
            assert row["reference_touchdowns_hz"] == pytest.approx(2 / cycle_s)
            assert row["reference_swing_travel_m"] == pytest.approx(abs(row["command"][0]) * cycle_s, rel=0.02)
    assert mod.exported_checkpoint(run) == run / "checkpoints" / "model_1.pt"  # the run exported checkpoint 1
    with pytest.raises(SystemExit, match="no readable selection.json"):
        mod.exported_checkpoint(tmp_path)


def _rates_the_falls(run, tmp_path):
    """bench/box_fall_rate.py: its seed-0 draw is bench_box.py's map of the exported checkpoint (the same robots,
    commands and falls), and its totals are the sums of its draws."""
    from gaitref.authoring.library import load_with_robot
    from gaitref.deploy.schedule import Segment
    from rl.evaluation.box import map_gains
    from rl.evaluation.policy import evaluate_box

    out = tmp_path / "fall_rate.json"
    p = subprocess.run([sys.executable, str(ROOT / "bench" / "box_fall_rate.py"), str(run), "--exported", "--seeds",
                        "2", "--robots", "1", "--json", str(out)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    rate = json.loads(out.read_text())
    lib, robot = load_with_robot(run / "library.npz")
    exported = run / "checkpoints" / "model_1.pt"
    _, grid = evaluate_box(robot, lib, run, [Segment(0.1, (0.1, 0.0, 0.0))], envs=1, checkpoint=exported,
                           map_counts=(5, 3, 5), map_robots=1)
    assert rate["checkpoint"] == "model_1.pt" and [d["seed"] for d in rate["draws"]] == [0, 1]
    assert rate["robots_started"] == 2 * len(grid.commands)  # the box fixes vy: 5 x 1 x 5 commands, 1 robot each
    assert 0 <= rate["falls_in_reachable_box"] <= rate["robots_started"]
    assert rate["falls_in_reachable_box"] == sum(d["falls_in_reachable_box"] for d in rate["draws"])
    assert rate["draws_without_fall"] == sum(d["falls_in_reachable_box"] == 0 for d in rate["draws"])
    g = map_gains(grid, lib.reachable_box())
    first = rate["draws"][0]
    assert (first["within_bounds"], first["falls_in_reachable_box"]) == (g.within_bounds, g.falls_in_reachable_box)
    assert sum(f for _, f in first["fallen_at"]) == sum(grid.falls)
    other = subprocess.run([sys.executable, str(ROOT / "bench" / "box_fall_rate.py"), str(run), "--seeds", "1",
                            "--robots", "1", "--commands", "vx=-0.1:0.1", "--json", str(out)],
                           capture_output=True, text=True)
    assert other.returncode == 0, other.stderr
    on_other = json.loads(out.read_text())  # another box: its own 5 x 1 x 1 map
    assert on_other["robots_started"] == 5 and on_other["box"] == "vx=-0.1:0.1"
    for argv, match in ((["--seeds", "0"], "at least 1"), (["--exported", "--checkpoint", str(exported)], "not both"),
                        (["--commands", "vx=0:0.9"], "exceeds the library's vx range")):
        bad = subprocess.run([sys.executable, str(ROOT / "bench" / "box_fall_rate.py"), str(run), *argv],
                             capture_output=True, text=True)
        assert bad.returncode != 0 and match in bad.stderr


def _evaluates_a_chosen_checkpoint(run, tmp_path):
    """bench/bench_box.py's path: evaluate_box on one checkpoint of the run, not the newest; a file that is not a
    checkpoint of it is a GaitrefError naming it."""
    from gaitref.authoring.library import load_with_robot
    from gaitref.deploy.schedule import Segment
    from gaitref.errors import GaitrefError
    from rl.evaluation.policy import evaluate_box
    from rl.runs.folder import checkpoints

    lib, robot = load_with_robot(run / "library.npz")
    found = checkpoints(run)
    assert len(found) >= 2
    sched = [Segment(0.3, (0.1, 0.0, 0.0))]
    oldest, _ = evaluate_box(robot, lib, run, sched, envs=2, checkpoint=found[-1][1])
    assert oldest.segments[0].command == [0.1, 0.0, 0.0] and oldest.envs == 2
    again, _ = evaluate_box(robot, lib, run, sched, envs=2, checkpoint=found[-1][1])
    noisy, _ = evaluate_box(robot, lib, run, sched, envs=2, checkpoint=found[-1][1], with_noise=True)
    assert again.segments[0].achieved == oldest.segments[0].achieved  # the mean action repeats
    assert noisy.segments[0].achieved != oldest.segments[0].achieved  # the sampled one walks otherwise
    # a box of its own (a run trained on a wider box, judged on a narrower one): the map's grid spans that box
    _, grid = evaluate_box(robot, lib, run, sched, envs=2, checkpoint=found[-1][1], map_counts=(2, 1, 1),
                           map_robots=1, box=((0.05, 0.15), (0.0, 0.0), (-0.2, -0.2)))
    assert np.allclose(grid.commands, [[0.05, 0.0, -0.2], [0.15, 0.0, -0.2]])
    bad = tmp_path / "model_7.pt"
    bad.write_bytes(b"not a checkpoint")
    with pytest.raises(GaitrefError, match="model_7.pt"):
        evaluate_box(robot, lib, run, sched, envs=2, checkpoint=bad)
    both = subprocess.run([sys.executable, str(ROOT / "bench" / "bench_box.py"), str(run), "--exported", "--select",
                           "box"], capture_output=True, text=True)
    assert both.returncode == 2 and "give --exported or --select, not both" in both.stderr


def test_box_turn_reads_the_fine_yaw_kernel_through_the_sway():
    """bench/box_turn.py's fine-kernel reading: a steady yaw rate has no sway and the kernel collected equals the
    kernel at the mean; a sway about the commanded mean costs the collected kernel what the mean does not."""
    from rl.rewards.terms import ANG_VEL_FINE_SIGMA2

    box_turn = _bench_module("box_turn")
    steady = box_turn._fine_yaw_reading(np.full((50, 2), 0.6), 0.8)
    assert steady["wz_sway"] == pytest.approx(0.0, abs=1e-12)
    assert steady["fine_wz_kernel"] == pytest.approx(steady["fine_wz_kernel_at_mean"])
    assert steady["fine_wz_kernel"] == pytest.approx(np.exp(-0.04 / ANG_VEL_FINE_SIGMA2))
    t = np.arange(100)[:, None]
    swaying = box_turn._fine_yaw_reading(0.8 + 0.3 * np.sin(2 * np.pi * t / 20) * np.ones((1, 2)), 0.8)
    assert swaying["wz_sway"] == pytest.approx(0.3 / np.sqrt(2), rel=1e-6)
    assert swaying["fine_wz_kernel_at_mean"] == pytest.approx(1.0, abs=1e-9)
    # E[exp(-a sin^2)] = exp(-a / 2) I0(a / 2), a = 0.3^2 / sigma^2: a third of the kernel lost to the sway alone
    a = 0.3**2 / ANG_VEL_FINE_SIGMA2
    assert swaying["fine_wz_kernel"] == pytest.approx(np.exp(-a / 2) * np.i0(a / 2), rel=1e-4)
    assert swaying["fine_wz_kernel"] < 0.7


def test_a_command_box_adds_fine_tracking_except_under_the_paper_preset():
    """on_command_box gives the default and robust presets the fine twins; the paper's stays Table 3."""
    from dataclasses import replace

    from gaitref.errors import ConfigError
    from rl.presets import on_command_box, preset_config
    from rl.rewards.terms import paper_rewards

    def boxed(name):
        base = preset_config(name)
        return replace(base, env=replace(base.env, commands=BOX, target=(0.1, 0.0, 0.0)))

    assert on_command_box(boxed("paper")).env.rewards == paper_rewards()
    for name in ("default", "robust"):
        cfg = on_command_box(boxed(name))
        assert "lin_vel_fine" in cfg.env.rewards.performance and cfg.env.commands == boxed(name).env.commands
        assert cfg.env.rewards.imitation == preset_config(name).env.rewards.imitation
    with pytest.raises(ConfigError):
        on_command_box(preset_config("default"))


def test_map_gains_are_achieved_over_commanded_inside_the_reachable_box():
    from rl.evaluation.box import MapReport, map_gains

    cmds = [[0.3, 0.0, 0.0], [-0.3, 0.0, 0.4], [0.1, 0.0, -0.8], [0.5, 0.0, 0.8], [0.3, 0.0, 0.8]]
    ach = [[0.27, 0.0, 0.0], [-0.15, 0.0, 0.4], [0.1, 0.0, -0.4], [0.5, 0.0, 0.8], [float("nan")] * 3]
    rep = MapReport(commands=cmds, achieved=ach, abs_error=np.abs(np.subtract(ach, cmds)).tolist(),
                    falls=[0, 0, 0, 1, 4], robots_per_point=4, seconds=6.0)
    box = {"vx": (-0.4, 0.4), "vy": (-0.2, 0.2), "wz": (-1.0, 1.0)}
    g = map_gains(rep, box)
    # vx: 0.3 -> 0.27 and -0.3 -> -0.15 (0.1 is below 0.2; 0.5 is outside the box; the last fell whole)
    assert g.vx_points == 2 and g.vx_gain == pytest.approx((0.9 + 0.5) / 2)
    assert g.wz_points == 2 and g.wz_gain == pytest.approx((1.0 + 0.5) / 2)
    # per side: the left turn 0.4 -> 0.4, the right turn -0.8 -> -0.4
    assert g.wz_gain_left == pytest.approx(1.0) and g.wz_gain_right == pytest.approx(0.5)
    # within both bounds without a fall: the first (vx err 0.03) only; the second misses vx by 0.15
    assert g.within_bounds == 1 and g.points == 5
    assert g.falls_in_reachable_box == 4  # the fall at vx 0.5 is outside the box
    assert np.isnan(map_gains(rep, None).vx_gain) and map_gains(rep, None).falls_in_reachable_box == 0


def test_cycle_demand_compares_a_cycle_with_the_servos(mos, lib, lib_file, tmp_path):
    """bench/cycle_demand.py: the peak speed is the cycle's own over the no-load speed; the stance torque carries the
    weight (the knees' grows as the body is lowered); a shallower, longer swing asks less speed of the knees."""
    mod = _bench_module("cycle_demand")
    d = mod.demand(lib, mos, (0.2, 0.0, 0.0))
    k = list(mos.joint_names).index("left_knee_pitch")
    cycle = lib.at(0.2)
    knee = d["joints"]["left_knee_pitch"]
    assert knee["speed_over_no_load"] == pytest.approx(np.abs(cycle.joint_vel[:, k]).max() / mos.v_max[k], abs=1e-3)
    assert 0.2 < knee["stance_torque_over_stall"] < 1.0 and d["most_loaded"].endswith("knee_pitch")
    tau = mod.stance_torque_nm(mos, cycle)
    single = np.flatnonzero(cycle.contact.sum(axis=1) == 1)
    assert len(single) and np.abs(tau[single]).max() > np.abs(tau[cycle.contact.all(axis=1)]).max() * 0.9
    grid = L.parse_grid("vx=0.2")
    shallow = L.build_library(mos, grid, gait={"swing_height": 0.025, "double_support": 0.1}, workers=1)
    low = L.build_library(mos, grid, gait={"body_height": mos.spec.gait_defaults["body_height"] - 0.01}, workers=1)
    assert mod.demand(shallow, mos, (0.2, 0, 0))["joints"]["left_knee_pitch"]["speed_over_no_load"] < \
        0.8 * knee["speed_over_no_load"]
    assert mod.demand(low, mos, (0.2, 0, 0))["joints"]["left_knee_pitch"]["stance_torque_over_stall"] > \
        knee["stance_torque_over_stall"]
    out = tmp_path / "demand.json"
    p = subprocess.run([sys.executable, str(ROOT / "bench" / "cycle_demand.py"), str(lib_file), "--commands",
                        "0.2,0,0;0.6,0,0", "--box", "vx=-0.2:0.2", "--json", str(out)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "could not reach" in p.stdout  # vx 0.6 is out of the library's reach: a line, not a failure
    (report,) = json.loads(out.read_text())
    assert [r["command"] for r in report["commands"]] == [[0.2, 0.0, 0.0], [0.6, 0.0, 0.0]]
    assert "error" in report["commands"][1] and report["gait"] == lib.meta["gait"]
    speeds = report["box_speeds"]  # vx -0.2, 0 and 0.2 at vy = wz = 0: three grid cycles
    ratio = [mod.demand(lib, mos, (v, 0, 0))["joints"] for v in (-0.2, 0.0, 0.2)]
    peaks = [max(j["speed_over_no_load"] for j in r.values()) for r in ratio]
    assert speeds["cycles"] == 3 and speeds["over_limit"] == sum(p > 1 for p in peaks)
    assert speeds["max_ratio"] == pytest.approx(max(peaks), abs=2e-3)
    again = subprocess.run([sys.executable, str(ROOT / "bench" / "cycle_demand.py"), "--redraw", str(out)],
                           capture_output=True, text=True)
    assert again.returncode == 0 and again.stdout == p.stdout
    bad = subprocess.run([sys.executable, str(ROOT / "bench" / "cycle_demand.py"), str(tmp_path / "none.npz")],
                         capture_output=True, text=True)
    assert bad.returncode != 0 and "Traceback" not in bad.stderr


def test_train_notes_the_box_cycles_the_servos_cannot_follow(mos, lib):
    """box_speed_demand counts the reachable grid cycles inside a box whose fastest joint exceeds its no-load speed;
    servo_speed_note says so in one line, and says nothing when every cycle is within the limits."""
    from types import SimpleNamespace

    from rl.env.commands import servo_speed_note

    d = L.box_speed_demand(lib, mos, BOX)
    vx, vy, wz = (lib.axes[a] for a in L.AXES)
    inside = [(i, j, k) for i in range(len(vx)) for j in range(len(vy)) for k in range(len(wz))
              if abs(vx[i]) <= 0.2 + 1e-9 and abs(vy[j]) <= 0.1 + 1e-9 and abs(wz[k]) <= 0.5 + 1e-9
              and lib.reachable[i, j, k]]
    peaks = [float((np.abs(lib.cycles["joint_vel"][c]).max(axis=0) / mos.v_max).max()) for c in inside]
    assert d.cycles == len(inside) == 27 and d.over_limit == sum(p > 1 for p in peaks) > 0
    assert d.max_ratio == pytest.approx(max(peaks)) and d.median_ratio == pytest.approx(np.median(peaks))
    note = servo_speed_note(BOX, lib, mos)
    assert note.startswith(f"{d.over_limit} of the library's 27 reachable cycles") and "\n" not in note
    assert servo_speed_note(BOX, lib, SimpleNamespace(v_max=mos.v_max * 10)) is None
    empty = L.box_speed_demand(lib, mos, ((0.7, 0.8), (0, 0), (0, 0)))
    assert empty.cycles == 0 and np.isnan(empty.max_ratio)
