"""The deploy report card (gaitref eval RUN --deploy): every condition a row, exit 3 unless all pass."""

from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np

from gaitref.errors import EXIT_CHECK_FAILED
from rl.evaluation.report_card import CONDITIONS, LOAD_BOUNDS, servo_load


def test_the_card_of_an_untrained_policy_has_every_row_and_exits_3(cli, tiny_run, tmp_path):
    """A tiny run does not walk: the card is NOT READY (exit 3, one problem line per failed row), its JSON holds
    every condition in order with its figures, and the PNG is written."""
    js, png = tmp_path / "card.json", tmp_path / "card.png"
    code, out, err = cli(["eval", tiny_run.path, "--deploy", "--envs", 2, "--seconds", 1.0, "--json", js,
                          "--card", png])
    assert code == EXIT_CHECK_FAILED, err
    assert "NOT READY FOR HARDWARE" in err and "training physics:" in err
    card = json.loads(js.read_text())
    assert [r["name"] for r in card["rows"]] == [name for name, _ in CONDITIONS]
    assert card["passed"] is False and card["robots"] == 2
    rows = {r["name"]: r for r in card["rows"]}
    assert rows["training physics"]["passed"] is False and "achieved" in rows["training physics"]["figures"]
    assert rows["servos: BAM m6 friction"]["passed"] is not None  # MOS names its servos: the row runs
    load = rows["servo load"]["figures"]
    assert len(load["joints"]) == 20 and all(c > 0 for c in load["continuous_torque_nm"])
    assert png.stat().st_size > 10_000
    for name, _ in CONDITIONS:
        assert name in out


def test_card_needs_deploy_and_refuses_other_outputs(cli, tiny_run, tmp_path):
    code, _, err = cli(["eval", tiny_run.path, "--card", tmp_path / "c.png"])
    assert code == 2 and "--card goes with --deploy" in err
    code, _, err = cli(["eval", tiny_run.path, "--deploy", "--video", tmp_path / "v.mp4"])
    assert code == 2 and "--deploy runs its own conditions" in err
    assert not (tmp_path / "c.png").exists()


def _meter(nj: int, **values) -> SimpleNamespace:
    base = {"sum_sq": np.full(nj, 0.01), "at_env": np.zeros(nj), "n": 100, "peak": np.full(nj, 0.5)}
    return SimpleNamespace(**{**base, **values})


def test_servo_load_judges_heat_envelope_and_speed(mos):
    """Within every bound it passes; a knee 50 % of the time at its envelope, RMS motor torque above the
    continuous rating, or a joint past its no-load speed each fail, naming the joint."""
    nj = mos.nj
    assert servo_load(_meter(nj), mos).passed
    knee = mos.joint_names.index("left_knee_pitch")
    at_env = np.zeros(nj)
    at_env[knee] = 50
    row = servo_load(_meter(nj, at_env=at_env), mos)
    assert not row.passed and "left_knee_pitch" in row.line and "envelope_share" in row.line
    hot = np.full(nj, 0.01)
    hot[knee] = (1.5 * mos.servos[knee].continuous_torque_nm) ** 2 * 100
    row = servo_load(_meter(nj, sum_sq=hot), mos)
    assert not row.passed and "rms_over_continuous" in row.line
    fast = np.full(nj, 0.5)
    fast[knee] = 1.1 * mos.v_max[knee]
    row = servo_load(_meter(nj, peak=fast), mos)
    assert not row.passed and "speed_over_no_load" in row.line
    assert LOAD_BOUNDS["rms_over_continuous"] == 1.0


def test_hold_still_zeroes_every_velocity_and_the_observation_follows(mos, mos_ref_04):
    """The standing start: base and joint velocities zero, and the next observation reads them."""
    from dataclasses import replace

    from rl.env.mimic import MimicEnv
    from rl.presets import default_config

    cfg = default_config()
    env = MimicEnv(mos, mos_ref_04, replace(cfg.env, num_envs=2, threads=1))
    ids = np.arange(2)
    env.reset_envs(ids, phases=np.array([3, 10]))
    env.get_observations()
    env.hold_still(ids)
    assert np.all(env._qvel == 0)
    obs = env.get_observations()["policy"].numpy()
    names = [n for n, _ in env.layout.actor]
    start = sum(n for _, n in env.layout.actor[:names.index("joint_vel")])
    assert np.allclose(obs[:, start:start + mos.nj], 0)


def test_progress_names_the_failed_check_of_each_evaluation(tiny_run):
    """progress.csv's eval_failed holds the criterion's first failed check wherever an evaluation did not walk,
    and plot-run's reader skips it (a text column)."""
    import csv

    from rl.runs.curves import read_progress

    rows = [r for r in csv.DictReader((tiny_run.path / "progress.csv").open()) if r["walks"] != ""]
    assert rows
    for r in rows:
        assert (r["eval_failed"] == "") == (r["walks"] == "1")
    assert "eval_failed" not in read_progress(tiny_run.path)


def test_eval_sim_to_sim_judges_in_plays_physics_like_the_cards_row(cli, tiny_run, tmp_path):
    """``eval --sim-to-sim`` is the card's sim-to-sim row alone: the same figures for the same robots and seconds,
    and not the training physics' figures; with --deploy it is refused before anything runs."""
    args = ["--envs", 2, "--seconds", 1.0]
    for name, extra in (("train", []), ("s2s", ["--sim-to-sim"])):
        code, out, err = cli(["eval", tiny_run.path, *args, *extra, "--json", tmp_path / f"{name}.json"])
        assert code == 0, err
    assert "in play's physics" in out
    code, _, err = cli(["eval", tiny_run.path, "--deploy", *args, "--json", tmp_path / "card.json"])
    card = {r["name"]: r["figures"] for r in json.loads((tmp_path / "card.json").read_text())["rows"]}
    s2s, train = (json.loads((tmp_path / f"{n}.json").read_text()) for n in ("s2s", "train"))
    np.testing.assert_allclose(s2s["achieved"], card["sim-to-sim physics"]["achieved"])
    np.testing.assert_allclose(train["achieved"], card["training physics"]["achieved"])
    assert not np.allclose(s2s["achieved"], train["achieved"])
    code, _, err = cli(["eval", tiny_run.path, "--deploy", "--sim-to-sim"])
    assert code == 2 and "--sim-to-sim is for one-target runs without --deploy" in err
