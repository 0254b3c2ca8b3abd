"""``gaitref play`` and the ONNX controller: the same observation and actions as training, no torch."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch

from gaitref.deploy import controller, policy_file, schedule
from gaitref.errors import PlayerError
from rl.env.mimic import MimicEnv

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "examples" / "policies" / "mos_vx0.4"


def _sensors(env: MimicEnv, e: int) -> controller.Sensors:
    return controller.Sensors(base_quat_wxyz=env._qpos[e, 3:7].copy(), base_ang_vel=env._qvel[e, 3:6].copy(),
                          joint_pos=env._qpos[e, env.index.qpos].copy(), joint_vel=env._qvel[e, env.index.dof].copy())


def test_the_controller_builds_trainings_observation_and_targets(mos, tiny_run):
    run, ref, cfg = tiny_run.path, tiny_run.ref, tiny_run.cfg
    info = policy_file.read_policy_info(run / "policy.json")
    env = MimicEnv(mos, ref, replace(cfg.env, num_envs=4), seed=5)
    ctrl = controller.PolicyController(run / "policy.onnx", info)
    rng = np.random.default_rng(0)
    for _ in range(7):  # somewhere mid-episode, with non-zero last actions
        env.step(torch.from_numpy(rng.normal(0, 0.3, (4, mos.nj)).astype(np.float32)))
    obs = env.get_observations()["policy"].numpy()
    for e in range(4):
        ctrl.frame, ctrl.last_action = int(env.phase_index()[e]), env.last_action[e].copy()
        mine = ctrl.observation(_sensors(env, e), env.command)
        np.testing.assert_allclose(mine[0], obs[e], atol=2e-5)
        a = ctrl.actions(mine)
        expected = np.clip(env.action_offset()[e] + cfg.env.action_scale * a, env._ctrl_lo, env._ctrl_hi)
        got = np.clip(ctrl.step(_sensors(env, e), env.command), env._ctrl_lo, env._ctrl_hi)
        np.testing.assert_allclose(got, expected, atol=1e-9)


def test_onnx_actions_equal_the_torch_actors(mos, tiny_run):
    from rl.evaluation.policy import load_policy

    run, ref, cfg = tiny_run.path, tiny_run.ref, tiny_run.cfg
    env = MimicEnv(mos, ref, replace(cfg.env, num_envs=4), seed=2)
    actor = load_policy(run, env, cfg)
    info = policy_file.read_policy_info(run / "policy.json")
    ctrl = controller.PolicyController(run / "policy.onnx", info)
    obs = env.get_observations()
    with torch.inference_mode():
        expected = actor(obs).numpy()
    got = np.stack([ctrl.actions(obs["policy"].numpy()[e:e + 1]) for e in range(4)])
    np.testing.assert_allclose(got, expected, atol=1e-5)


def _run_without_torch(args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    """Run the CLI in a fresh interpreter where ``import torch`` (and rl) fail."""
    code = ("import sys; sys.modules['torch'] = None; sys.modules['rl'] = None\n"
            "from gaitref_cli.main import main\n"
            f"main({args!r})")
    env = {**os.environ, "MUJOCO_GL": "egl"}
    return subprocess.run([sys.executable, "-c", code], cwd=cwd, capture_output=True, text=True, env=env, timeout=300)


def test_play_runs_headless_without_torch(tiny_run, tmp_path):
    run = tiny_run.path
    out = tmp_path / "play.json"
    p = _run_without_torch(["play", str(run), "--seconds", "1", "--json", str(out), "--no-viewer"], tmp_path)
    assert p.returncode == 0, p.stderr
    assert f"play {run}" in p.stdout
    rep = json.loads(out.read_text())
    assert rep["physics"]["timestep"] == 0.0025 and rep["physics"]["solver_iterations"] == 50  # not training's
    assert rep["physics"]["solver"] == "newton"
    if rep["fell_at_s"] is None:  # the whole second was played ...
        assert rep["walk"]["seconds"] == pytest.approx(1.0)
    else:  # ... or the report says when it fell, and stops 0.5 s after that
        assert 0 < rep["fell_at_s"] <= 1.0
        assert min(1.0, rep["fell_at_s"] + 0.5) <= rep["walk"]["seconds"] <= min(1.0, rep["fell_at_s"] + 0.56)
        assert f"FELL after {rep['fell_at_s']:.2f} s" in p.stdout
    # --training-physics: what policy.json says the policy was trained on (the default preset: PGS, 4 iterations)
    p = _run_without_torch(["play", str(run), "--seconds", "0.2", "--json", str(out), "--no-viewer",
                            "--training-physics"], tmp_path)
    assert p.returncode == 0, p.stderr
    physics = json.loads(out.read_text())["physics"]
    assert (physics["timestep"], physics["solver"], physics["solver_iterations"]) == (0.005, "pgs", 4)


def test_the_shipped_policy_walks_in_sim_to_sim(tmp_path):
    """The policy in examples/ (trained by `make demo`'s recipe) walks in the sim-to-sim setting."""
    out = tmp_path / "play.json"
    p = _run_without_torch(["play", str(SHIPPED / "policy.onnx"), "--seconds", "8", "--json", str(out),
                            "--no-viewer"], tmp_path)
    assert p.returncode == 0, p.stderr
    rep = json.loads(out.read_text())
    assert rep["fell_at_s"] is None
    vx = rep["segments"][0]["achieved"][0]
    assert 0.25 < vx < 0.55, vx
    w = rep["walk"]
    assert 0.7 * w["reference_step_frequency_hz"] < w["step_frequency_hz"] < 1.3 * w["reference_step_frequency_hz"]


def test_a_schedule_reports_each_segment(tmp_path):
    sched = tmp_path / "s.toml"
    sched.write_text("[[segment]]\nseconds = 1.0\ncommand = [0.4, 0, 0]\n\n"
                     "[[segment]]\nseconds = 0.5\ncommand = [0.2, 0, 0.3]\n")
    out = tmp_path / "play.json"
    p = _run_without_torch(["play", str(SHIPPED), "--schedule", str(sched), "--json", str(out), "--no-viewer"],
                           tmp_path)
    assert p.returncode == 0, p.stderr
    segs = json.loads(out.read_text())["segments"]
    assert [s["start_s"] for s in segs] == pytest.approx([0.0, 1.0])
    assert segs[1]["command"] == [0.2, 0.0, 0.3]


def test_deploy_loop_example_runs_without_torch(tmp_path):
    code = ("import sys, runpy; sys.modules['torch'] = None; sys.modules['rl'] = None\n"
            f"sys.argv = ['deploy_loop.py', {str(SHIPPED)!r}, '--seconds', '2']\n"
            f"runpy.run_path({str(ROOT / 'examples' / 'deploy_loop.py')!r}, run_name='__main__')")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "ran 100 control steps" in p.stdout


@pytest.fixture
def policy_copy(tmp_path):
    d = tmp_path / "pol"
    d.mkdir()
    for f in ("policy.onnx", "policy.json"):
        (d / f).write_bytes((SHIPPED / f).read_bytes())
    return d


@pytest.mark.parametrize("breakage, message", [
    (lambda d: (d / "policy.json").unlink(), "policy.json must sit beside"),
    (lambda d: (d / "policy.onnx").unlink(), "no such file"),
    (lambda d: (d / "policy.json").write_text("{not json"), "not valid JSON"),
    (lambda d: (d / "policy.onnx").write_bytes(b"garbage"), "not a loadable ONNX policy"),
    (lambda d: _edit(d, lambda m: m["observation"]["actor"].append(["foot_force", 2])), "unknown to this player"),
    (lambda d: _edit(d, lambda m: m.__setitem__("action_scale", "big")), "action_scale"),
    (lambda d: _edit(d, lambda m: m.__setitem__("model_hash", "sha256:0")), "another model"),
    (lambda d: _edit(d, lambda m: m["q_nominal"].pop()), "q_nominal"),
    (lambda d: _edit(d, lambda m: m.__setitem__("training_physics", {"solver": "lcp"})), "training_physics"),
    (lambda d: _edit(d, lambda m: m.__setitem__("training_physics", {"timestep": 0.003})), "training_physics"),
])
def test_broken_policy_files_give_one_line_errors(cli, policy_copy, breakage, message):
    breakage(policy_copy)
    code, out, err = cli(["play", policy_copy, "--seconds", "0.2", "--no-viewer"])
    assert code == 2, (out, err)
    assert message in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def _edit(d: Path, change) -> None:
    meta = json.loads((d / "policy.json").read_text())
    change(meta)
    (d / "policy.json").write_text(json.dumps(meta))


@pytest.mark.parametrize("args, message", [
    (["--command", "0.4,0"], "three numbers"),
    (["--command", "0.4,0,0", "--schedule", "x.toml"], "not both"),
    (["--seconds", "-1"], "seconds must be"),
    (["--start", "sitting"], "start must be"),
    (["--schedule", "missing.toml"], "does not exist"),
])
def test_bad_play_options_give_one_line_errors(cli, args, message):
    code, out, err = cli(["play", SHIPPED, "--no-viewer", *args])
    assert code == 2, (out, err)
    assert message in err and "Traceback" not in err


def test_a_bad_schedule_names_its_segment(tmp_path):
    s = tmp_path / "s.toml"
    s.write_text("[[segment]]\nseconds = 1\ncommand = [0.4, 0, 0]\n[[segment]]\nseconds = 1\ncommand = [1, 2]\n")
    with pytest.raises(PlayerError, match="segment 2: command must be three numbers"):
        schedule.read_schedule(s)
    s.write_text("[[segment]]\nseconds = 1\ncommand = [0.4, 0, 0]\nspeed = 3\n")
    with pytest.raises(PlayerError, match="segment 1: only seconds and command"):
        schedule.read_schedule(s)


def test_projected_gravity_matches_trainings():
    from gaitref.rotations import quat_rotate_inverse

    rng = np.random.default_rng(1)
    q = rng.normal(size=(20, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    expected = quat_rotate_inverse(q, np.broadcast_to([0.0, 0.0, -1.0], (20, 3)))
    got = np.stack([policy_file.projected_gravity(x) for x in q])
    np.testing.assert_allclose(got, expected, atol=1e-12)


def test_play_judges_a_held_command_against_itself_and_a_schedule_against_the_target():
    """`play --command C` judges the walk against C (a box policy played off its target was reported against
    the target); a schedule of several segments against the policy's trained target."""
    from types import SimpleNamespace

    from gaitref.deploy.player import judged_command
    from gaitref.deploy.schedule import Segment

    info = SimpleNamespace(target=(0.3, 0.0, 0.0))
    assert judged_command(info, [Segment(10.0, (0.0, 0.15, 0.0))]) == (0.0, 0.15, 0.0)
    assert judged_command(info, [Segment(1.0, (0.0, 0.15, 0.0)), Segment(1.0, (0.1, 0, 0))]) == (0.3, 0.0, 0.0)
