"""End to end: a tiny `gaitref train` writes a checkpoint, resumes, exports TorchScript and ONNX; eval runs it."""

from __future__ import annotations

import csv
import json
from dataclasses import replace

import numpy as np
import onnx
import pytest
import torch

from gaitref.authoring import gait, reference
from gaitref.errors import Interrupted, TrainingError
from rl.config import EnvConfig, PPOConfig, TrainConfig
from rl.training.loop import train

TINY = ["--envs", "16", "--steps", "4", "--hidden", "8,8", "--eval-seconds", "0.5", "--save-interval", "1"]




@pytest.mark.slow
def test_tiny_training_checkpoints_resumes_exports_and_evaluates(tmp_path, ref_file, cli):
    """2 iterations, resume for 1 more, exported policies agree, eval reports velocity and gait."""
    run = tmp_path / "run"
    code, out, err = cli(["train", ref_file, "--target", "0.6,0,0", "--iterations", "2", "--out", run, *TINY])
    assert code == 0, err
    assert (run / "checkpoints" / "model_1.pt").exists()
    rows = list(csv.DictReader((run / "progress.csv").open()))
    assert [int(r["iteration"]) for r in rows] == [0, 1]
    for key in ("performance", "imitation", "omega_mean", "episode_length_s", "vx", "vy", "wz", "samples_per_s"):
        assert np.isfinite(float(rows[-1][key]))
    assert 0.0 <= float(rows[-1]["performance"]) <= 1.0
    cfg = json.loads((run / "config.json").read_text())
    assert cfg["reference_hash"] == reference.load(ref_file).meta["content_hash"]
    assert cfg["train"]["env"]["target"] == [0.6, 0.0, 0.0]
    import mujoco

    assert cfg["versions"]["mujoco"] == mujoco.__version__
    assert cfg["versions"]["torch"] == torch.__version__
    assert list(run.glob("tb/events.out.tfevents.*"))

    code, _, err = cli(["train", ref_file, "--resume", run, "--iterations", "1"])
    assert code == 0, err
    rows = list(csv.DictReader((run / "progress.csv").open()))
    assert [int(r["iteration"]) for r in rows] == [0, 1, 2]
    assert (run / "checkpoints" / "model_2.pt").exists()

    meta = json.loads((run / "policy.json").read_text())
    assert meta["robot"] == "mos" and meta["control_rate_hz"] == pytest.approx(50.0)
    n_obs = sum(n for _, n in meta["observation"]["actor"])
    model = onnx.load(str(run / "policy.onnx"))
    onnx.checker.check_model(model)
    assert [i.name for i in model.graph.input] == ["obs"]
    jit = torch.jit.load(str(run / "policy.pt"))
    assert jit(torch.zeros(1, n_obs)).shape == (1, len(meta["joint_names"]))

    code, out, err = cli(["eval", run, "--seconds", "1", "--json", tmp_path / "eval.json"])
    assert code == 0, err
    rep = json.loads((tmp_path / "eval.json").read_text())
    verdict = out.splitlines()[0]  # the printed verdict is the measured one (not a substring of both)
    assert verdict == ("WALKS (criterion v2, gaitref/criterion.py)" if rep["walks"] else
                       "DOES NOT WALK: " + "; ".join(rep["failed_checks"]))
    assert "target +0.600" in out
    assert rep["seconds"] == 1.0 and len(rep["achieved"]) == 3 and 0 <= rep["falls"] <= rep["envs"]
    assert rep["walks"] is (not rep["failed_checks"])

    png = tmp_path / "curves.png"
    assert cli(["plot-run", run, run, "--out", png])[0] == 0
    assert png.stat().st_size > 10_000


def test_existing_run_folder_is_not_overwritten(tmp_path, ref_file, cli):
    """Training into a non-empty folder without --resume is refused, and nothing there changes."""
    run = tmp_path / "run"
    run.mkdir()
    (run / "keep.txt").write_text("x")
    code, _, err = cli(["train", ref_file, "--iterations", "1", "--out", run, *TINY])
    assert code == 2 and "--resume" in err
    assert [p.name for p in run.iterdir()] == ["keep.txt"]


@pytest.mark.parametrize("argv, match", [
    (["--target", "0.6,0"], "--target must be vx,vy,wz"),
    (["--weights", "adamimic"], "unknown weighting"),
    (["--iterations", "0"], "must be >= 1"),
    (["--entropy-coef", "-1"], "--entropy-coef (entropy_coef) must be >= 0"),
    (["--desired-kl", "0"], "--desired-kl (desired_kl) must be > 0"),
    (["--target-curriculum", "--curriculum-max-falls", "2"],
     "--curriculum-max-falls (target_curriculum_max_falls) must be <= 1"),
    (["--epochs", "0"], "--epochs (num_learning_epochs) must be"),
    (["--mini-batches", "0"], "--mini-batches (num_mini_batches) must be"),
    (["--clock", "steered", "--clock-starts", "ahead"], "clock_starts must be one of range, toward"),
])
def test_bad_training_options_are_one_line_errors(tmp_path, ref_file, cli, argv, match):
    """Bad --target, --weights, counts: exit 2 with one line."""
    code, _, err = cli(["train", ref_file, "--out", tmp_path / "r", *argv])
    assert code == 2 and match in err and len(err.strip().splitlines()) == 1


def test_a_rewards_file_replaces_the_groups_it_names(tmp_path, ref_file, cli):
    """--rewards: each table given replaces the preset's group (saved in config.json); the others are kept."""
    f = tmp_path / "rewards.toml"
    f.write_text("[other]\nfell = -50.0\n\n[performance]\nlin_vel = 0.5\nlin_vel_fine = 0.5\n")
    run = tmp_path / "run"
    code, _, err = cli(["train", ref_file, "--iterations", "1", "--rewards", f, "--out", run, *TINY])
    assert code == 0, err
    rewards = json.loads((run / "config.json").read_text())["train"]["env"]["rewards"]
    assert rewards["other"] == {"fell": -50.0} and rewards["performance"] == {"lin_vel": 0.5, "lin_vel_fine": 0.5}
    assert rewards["imitation"] == {"joint_pos": 0.5, "foot_height": 0.5}  # the default preset's, kept


@pytest.mark.parametrize("text, match", [
    ("[performance]\nlin_vel = 0.9\nang_vel = 0.5\n", "summing to at most 1"),
    ("[other]\njump = 1.0\n", "unknown term 'jump'"),
    ("[bonus]\nfell = 1.0\n", "rewards must be a table with the groups"),
    ("[other\n", "rewards file"),
])
def test_bad_rewards_files_are_one_line_errors_before_any_run_folder(tmp_path, ref_file, cli, text, match):
    """A rewards file that breaks Eq. 4, names an unknown term or group, or is not TOML: exit 2, nothing written."""
    f = tmp_path / "rewards.toml"
    f.write_text(text)
    code, _, err = cli(["train", ref_file, "--rewards", f, "--out", tmp_path / "r", *TINY])
    assert code == 2 and match in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "r").exists()


def _tiny_cfg(iterations=3) -> TrainConfig:
    return TrainConfig(env=EnvConfig(num_envs=8, threads=1), iterations=iterations, save_interval=100,
                       eval_envs=2, eval_seconds=0.2,
                       ppo=PPOConfig(num_steps_per_env=4, actor_hidden=(8,), critic_hidden=(8,)))


def test_ctrl_c_writes_a_checkpoint(tmp_path, mos, ref_file):
    """A KeyboardInterrupt during training saves a checkpoint that --resume can continue from."""
    ref = reference.load(ref_file, mos)

    def interrupt(row, done, total):
        if done == 2:
            raise KeyboardInterrupt

    with pytest.raises(Interrupted) as info:
        train(mos, ref, _tiny_cfg(), tmp_path / "run", on_iteration=interrupt)
    assert info.value.checkpoint.exists()
    train(mos, ref, _tiny_cfg(1), tmp_path / "run", resume=True)
    rows = list(csv.DictReader((tmp_path / "run" / "progress.csv").open()))
    assert [int(r["iteration"]) for r in rows] == [0, 1, 2]


def test_nan_in_observations_names_the_block(tmp_path, mos, ref_file, monkeypatch):
    """A NaN appearing in the joint velocities stops training with a message naming that block."""
    from rl.env.mimic import MimicEnv

    ref = reference.load(ref_file, mos)
    original = MimicEnv._observe

    def poisoned(self):
        obs = original(self)
        start = sum(n for name, n in self.layout.actor[:4])
        if self.num_envs > 3:  # the training env (the evaluation's has 2)
            obs["policy"][3, start + 2] = float("nan")
        return obs

    monkeypatch.setattr(MimicEnv, "_observe", poisoned)
    with pytest.raises(TrainingError, match="'joint_vel'.*environment 3"):
        train(mos, ref, _tiny_cfg(), tmp_path / "run")


@pytest.mark.slow
def test_a_robot_onboarded_from_a_urdf_trains_evaluates_and_plays_without_robot_again(tmp_path, cli):
    """`robot init` -> make -> train --robot SPEC: eval and play then find the spec in the run's config.json
    (they said "not built in: pass --robot" before the run recorded it)."""
    from synthetic_biped import write_biped

    write_biped(tmp_path / "biped", gait=False)
    spec = tmp_path / "biped.toml"
    assert cli(["robot", "init", tmp_path / "biped" / "biped.urdf", "--out", spec])[0] == 0
    ref = tmp_path / "ref.npz"
    assert cli(["make", "--robot", spec, "--vx", "0.1", "--out", ref])[0] == 0
    run = tmp_path / "run"
    code, _, err = cli(["train", ref, "--robot", spec, "--target", "0.1,0,0", "--iterations", "1", "--out", run, *TINY])
    assert code == 0, err
    assert json.loads((run / "config.json").read_text())["robot_spec"] == str(spec.resolve())
    code, out, err = cli(["eval", run, "--seconds", "0.5", "--envs", "2"])
    assert code in (0, 3) and "not built in" not in err, err
    code, out, err = cli(["play", run, "--seconds", "0.5", "--no-viewer"])
    assert code in (0, 3) and "not built in" not in err, err


def test_desired_kl_sets_the_ppo_kl_target_over_the_preset():
    """--desired-kl (TrainOptions.desired_kl) replaces the preset's KL target; the rest of PPO is the preset's."""
    from rl.presets import TrainOptions, build_config

    base, cfg = build_config("default"), build_config("default", TrainOptions(desired_kl=0.05))
    assert base.ppo.desired_kl == 0.03 and cfg.ppo.desired_kl == 0.05
    assert cfg.ppo.entropy_coef == base.ppo.entropy_coef


def test_episode_seconds_sets_the_training_episode_and_nothing_else():
    """--episode-seconds (TrainOptions.episode_s) sets EnvConfig.episode_s (the time-out, tests/test_env.py);
    the rest of the preset stays."""
    from rl.presets import TrainOptions, build_config

    base, cfg = build_config("default"), build_config("default", TrainOptions(episode_s=8.0))
    assert base.env.episode_s == 20.0 and cfg.env.episode_s == 8.0
    assert replace(cfg, env=replace(cfg.env, episode_s=20.0)) == base


def test_a_reward_ramp_moves_the_training_envs_scale_with_the_samples_trained(tmp_path, mos, monkeypatch):
    """Every step of iteration k is taken at the ramp's scale after k iterations' samples (the update that follows
    iteration k moves it), progress.csv logs it, and the run's saved config keeps the ramp."""
    from rl.env.mimic import MimicEnv
    from rl.rewards.terms import default_rewards
    from rl.runs.folder import load_run_config

    seen: list[float] = []
    step = MimicEnv.step

    def recording_step(self, actions):  # noqa: ANN001, ANN202
        if self.num_envs == 8:  # the training envs, not the evaluation's
            seen.append(self.rewards.other["fell"])
        return step(self, actions)

    monkeypatch.setattr(MimicEnv, "step", recording_step)
    ref = reference.make_reference(mos, gait.GaitParams.for_robot(mos.spec.gait_defaults, vx=0.4, cycles=3))
    per_it = 8 * 4
    rewards = default_rewards().with_groups({"ramp": {"other.fell": [-10.0, per_it, 3 * per_it]}})
    cfg = TrainConfig(env=EnvConfig(num_envs=8, threads=1, rewards=rewards),
                      ppo=PPOConfig(num_steps_per_env=4, actor_hidden=(8,), critic_hidden=(8,)), iterations=4,
                      save_interval=2, eval_interval=4, eval_envs=2, eval_seconds=0.2)
    run = train(mos, ref, cfg, tmp_path / "run")
    assert seen == pytest.approx([-50.0] * 8 + [-30.0] * 4 + [-10.0] * 4)
    with (run / "progress.csv").open() as f:
        logged = [float(r["scale_other_fell"]) for r in csv.DictReader(f)]
    assert logged == pytest.approx([-50.0, -50.0, -30.0, -10.0])  # each iteration's, as its steps saw it
    assert TrainConfig.from_dict(load_run_config(run)["train"]).env.rewards == rewards
