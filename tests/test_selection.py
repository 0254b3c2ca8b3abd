"""Choosing the checkpoint a command-box run exports (rl.evaluation.selection, TrainConfig.select)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from gaitref.errors import ConfigError, GaitrefError
from rl.config import EnvConfig, TrainConfig
from rl.evaluation import selection as S
from rl.evaluation.box import MapReport, ScheduleReport, TrackingCriterion


def report(vx: float, wz: float, falls: int = 0) -> ScheduleReport:
    return ScheduleReport(envs=16, seconds=60.0, falls=falls, segments=[], mean_abs_error=[vx, 0.01, wz],
                          step_frequency_hz=3.3, reference_step_frequency_hz=3.33, swing_clearance_m=0.03,
                          reference_swing_height_m=0.04, tracks=not falls)


def test_the_score_is_the_errors_in_units_of_the_bounds_and_a_fall_disqualifies():
    crit = TrackingCriterion()
    assert S.schedule_score(report(crit.vx_error, crit.wz_error)) == pytest.approx(2.0)
    assert S.schedule_score(report(0.02, 0.1)) == pytest.approx(0.25 + 0.5)
    assert S.schedule_score(report(0.02, 0.1), TrackingCriterion(vx_error=0.04, wz_error=0.1)) == pytest.approx(1.5)
    assert math.isinf(S.schedule_score(report(0.0, 0.0, falls=1)))


def test_candidates_are_the_later_half_and_always_hold_the_newest():
    found = [(it, Path(f"model_{it}.pt")) for it in (557, 0, 50, 250, 300, 550)]
    assert [it for it, _ in S.candidate_checkpoints(found)] == [300, 550, 557]
    assert [it for it, _ in S.candidate_checkpoints(found, later_fraction=0.1)] == [550, 557]
    assert [it for it, _ in S.candidate_checkpoints([(0, Path("model_0.pt"))])] == [0]
    with pytest.raises(GaitrefError, match="no checkpoint"):
        S.candidate_checkpoints([])


def test_the_best_scoring_later_checkpoint_is_chosen_ties_to_the_newer(monkeypatch, tmp_path):
    import rl.evaluation.policy as P
    import rl.runs.folder as F

    errors = {0: (0.0, 0.0, 0), 100: (0.03, 0.10, 0), 150: (0.01, 0.02, 2), 200: (0.02, 0.05, 0),
              250: (0.04, 0.0, 0), 300: (0.02, 0.05, 0)}
    found = [(it, tmp_path / f"model_{it}.pt") for it in sorted(errors, reverse=True)]  # newest first, as on disk
    monkeypatch.setattr(F, "checkpoints", lambda run: found)
    seen = []
    monkeypatch.setattr(P, "evaluate_box", lambda robot, lib, run, envs, checkpoint: (
        report(*errors[int(checkpoint.stem.split("_")[1])]), None))
    sel = S.select_checkpoint(None, None, tmp_path, on_candidate=seen.append)
    # iteration 0 (never scored: the earlier half) would win; 150 fell; 200, 250 and 300 tie at 0.5: the newest
    assert [c.iteration for c in sel.candidates] == [150, 200, 250, 300] == [c.iteration for c in seen]
    assert sel.iteration == 300 and sel.path == tmp_path / "model_300.pt"
    assert math.isinf(sel.candidates[0].score) and sel.candidates[1].score == pytest.approx(0.5)
    d = sel.to_dict()
    assert d["checkpoint"] == "model_300.pt" and d["candidates"][0]["score"] is None  # JSON has no inf


def test_select_schedule_and_box_need_a_command_box():
    box = EnvConfig(commands=((0.0, 0.2), (0.0, 0.0), (0.0, 0.0)), target=(0.1, 0.0, 0.0))
    for mode in ("schedule", "box", "gains"):
        assert TrainConfig(env=box, select=mode).select == mode
        with pytest.raises(ConfigError, match=f"--select {mode} chooses .* needs --commands"):
            TrainConfig(select=mode)
    with pytest.raises(ConfigError, match="select must be one of last, schedule, box, gains"):
        TrainConfig(env=box, select="best")
    with pytest.raises(GaitrefError, match="by 'schedule', 'box' or 'gains'"):
        S.select_checkpoint(None, None, Path("."), mode="last")


def test_probe_commands_are_drawn_inside_the_box_and_the_reachable_box_by_their_seed():
    box = ((-0.3, 0.5), (-0.15, 0.15), (-0.8, 0.8))
    reach = {"vx": (-0.4, 0.4), "vy": (-0.2, 0.2), "wz": (-0.6, 1.0)}
    probe = S.StartsProbe(commands=500)
    c = S.probe_commands(box, reach, probe)
    assert c.shape == (500, 3) and probe.starts == 500 * 4 * 2
    lo, hi = np.array([-0.3, -0.15, -0.6]), np.array([0.4, 0.15, 0.8])  # the two boxes' overlap
    assert np.all(c >= lo) and np.all(c <= hi)
    on_edge = np.isclose(c, lo) | np.isclose(c, hi)
    assert np.all(np.abs(on_edge.mean(0) - probe.edge_share) < 0.07)  # half of each axis on a bound
    assert np.all(np.abs(np.isclose(c, hi).mean(0) - probe.edge_share / 2) < 0.06)  # either bound alike
    inner = c[~on_edge[:, 0], 0]
    assert abs(inner.mean() - lo[0] / 2 - hi[0] / 2) < 0.04 and inner.min() < lo[0] + 0.05  # the rest spread over it
    assert 30 < np.all(on_edge, axis=1).sum() < 95  # about one in eight a corner
    assert not np.any(np.isclose(S.probe_commands(box, reach, S.StartsProbe(commands=200, edge_share=0.0)), lo))
    assert np.array_equal(c, S.probe_commands(box, reach, probe))
    assert not np.allclose(c, S.probe_commands(box, reach, S.StartsProbe(commands=500, seed=7)))
    assert np.all(S.probe_commands(box, None, probe) <= np.array([0.5, 0.15, 0.8]))
    fixed = S.probe_commands(((0.0, 0.2), (0.0, 0.0), (0.0, 0.0)), None, probe)
    assert np.all(fixed[:, 1:] == 0.0)  # a fixed axis stays fixed
    with pytest.raises(GaitrefError, match="do not overlap"):
        S.probe_commands(box, {**reach, "vx": (0.6, 0.8)}, probe)
    with pytest.raises(GaitrefError, match="at least one command"):
        S.StartsProbe(draws=0)
    with pytest.raises(GaitrefError, match="edge_share is a probability"):
        S.StartsProbe(edge_share=1.5)


def map_report(errors: list[tuple[float, float]], falls: list[int], robots: int = 4) -> MapReport:
    err = [[vx, 0.0, wz] for vx, wz in errors]
    return MapReport(commands=[[0.0, 0.0, 0.0]] * len(err), achieved=err, abs_error=err, falls=falls,
                     robots_per_point=robots, seconds=6.0)


def test_starts_result_counts_every_draws_falls_and_averages_the_tracked_commands():
    crit = TrackingCriterion()
    a = map_report([(crit.vx_error, 0.0), (0.0, crit.wz_error)], [0, 1])
    b = map_report([(float("nan"), float("nan")), (2 * crit.vx_error, crit.wz_error)], [4, 0])
    r = S.starts_result([a, b])
    assert (r.falls, r.starts) == (5, 16)
    assert r.tracking_error == pytest.approx((1 + 1 + 3) / 3)  # the command whose robots all fell has no error
    assert math.isinf(S.starts_result([map_report([(float("nan"), float("nan"))], [4])]).tracking_error)


def test_with_starts_the_fewest_falls_rank_first_then_the_tracking_then_the_newer():
    def cand(it, falls, err, start_falls, start_err):
        return S.CandidateScore(iteration=it, score=0.0, mean_abs_error=(err, 0.0, 0.0), falls=falls,
                                starts=S.StartsResult(falls=start_falls, starts=800, tracking_error=start_err))

    cs = [cand(100, 0, 0.0, 3, 0.1), cand(200, 1, 0.0, 1, 0.1), cand(300, 0, 0.08, 1, 0.5),
          cand(400, 0, 0.04, 1, 1.2), cand(500, 0, 0.08, 1, 0.5)]
    assert [c.iteration for c in sorted(cs, key=S.rank_key)] == [500, 300, 400, 200, 100]
    assert "starts across the box: 1 of 800 fell, tracking error 0.50" in cs[2].line()
    plain = S.CandidateScore(iteration=1, score=0.3, mean_abs_error=(0.0, 0.0, 0.0), falls=0)
    assert S.rank_key(plain) == (0.3, -1, 0) and "starts" not in plain.line()


def test_by_the_box_the_checkpoint_that_falls_least_across_it_is_chosen(monkeypatch, tmp_path):
    import rl.evaluation.policy as P
    import rl.runs.folder as F

    # iteration: schedule (vx err, wz err, falls), starts (falls, tracking error)
    table = {0: ((0.0, 0.0, 0), (0, 0.0)), 300: ((0.01, 0.02, 0), (6, 0.3)), 400: ((0.03, 0.1, 0), (1, 0.9)),
             500: ((0.02, 0.05, 0), (1, 0.6)), 600: ((0.0, 0.0, 1), (1, 0.1))}
    found = [(it, tmp_path / f"model_{it}.pt") for it in sorted(table, reverse=True)]
    monkeypatch.setattr(F, "checkpoints", lambda run: found)
    monkeypatch.setattr(P, "evaluate_box", lambda robot, lib, run, envs, checkpoint: (
        report(*table[int(checkpoint.stem.split("_")[1])][0]), None))
    probes = []

    def starts(robot, lib, run, probe):
        probes.append(probe)
        def result(path):
            falls, error = table[int(path.stem.split("_")[1])][1]
            return S.StartsResult(falls=falls, starts=800, tracking_error=error)

        return result

    monkeypatch.setattr(S, "_starts_evaluator", starts)
    by_schedule = S.select_checkpoint(None, None, tmp_path)
    assert by_schedule.iteration == 300 and by_schedule.mode == "schedule" and not probes  # no starts probed
    assert all(c.starts is None for c in by_schedule.candidates) and "probe" not in by_schedule.to_dict()
    sel = S.select_checkpoint(None, None, tmp_path, mode="box", probe=S.StartsProbe(commands=10))
    # of the later half (300-600), 300 tracks the schedule best but fell 6 times across the box; 600 fell on the
    # schedule and once across it; 400 and 500 fell once each: 500 tracks better (0.25 + 0.25 + 0.6 against
    # 0.375 + 0.5 + 0.9)
    assert sel.iteration == 500 and probes == [S.StartsProbe(commands=10)]
    d = sel.to_dict()
    assert d["mode"] == "box" and d["probe"]["commands"] == 10 and d["candidates"][0]["starts"]["falls"] == 6


def test_the_starts_gains_are_achieved_over_commanded_at_commands_of_at_least_0_2():
    # vx commands 0.4 (achieved 0.36), -0.3 (-0.3), 0.1 (too small to judge: left out); wz 0.8 (0.6), 0 (left out);
    # a command whose robots all fell has no achieved velocity and is left out of the gains too
    cmd = [[0.4, 0.0, 0.8], [-0.3, 0.1, 0.0], [0.1, 0.0, 0.0], [0.5, 0.0, -0.5]]
    ach = [[0.36, 0.0, 0.6], [-0.3, 0.1, 0.0], [0.0, 0.0, 0.0], [float("nan")] * 3]
    err = np.abs(np.array(ach) - np.array(cmd)).tolist()
    rep = MapReport(commands=cmd, achieved=ach, abs_error=err, falls=[0, 0, 0, 4], robots_per_point=4, seconds=6.0)
    r = S.starts_result([rep, rep])
    assert r.vx_gain == pytest.approx((0.9 + 1.0) / 2) and r.wz_gain == pytest.approx(0.75)
    assert (r.falls, r.starts) == (8, 32)
    assert "gains vx 0.950 wz 0.750" in S.CandidateScore(1, 0.0, (0.0, 0.0, 0.0), 0, starts=r).line()
    flat = MapReport(commands=[[0.1, 0.0, 0.0]], achieved=[[0.1, 0.0, 0.0]], abs_error=[[0.0] * 3], falls=[0],
                     robots_per_point=4, seconds=6.0)
    assert math.isnan(S.starts_result([flat]).vx_gain) and math.isnan(S.starts_result([flat]).wz_gain)


def test_the_gain_shortfall_is_the_distance_outside_the_band():
    assert S.GAIN_BAND == (0.9, 1.1)
    assert S.gain_shortfall(0.95, 1.1) == 0.0
    assert S.gain_shortfall(0.85, 1.0) == pytest.approx(0.05)
    assert S.gain_shortfall(0.8, 1.2) == pytest.approx(0.2)
    assert S.gain_shortfall(float("nan"), 0.7) == pytest.approx(0.2)  # an unknown gain adds nothing
    assert S.gain_shortfall(0.5, 0.5, band=(0.4, 0.6)) == 0.0


def test_by_gains_a_fall_free_checkpoint_short_of_the_band_loses_to_one_within_it(monkeypatch, tmp_path):
    import rl.evaluation.policy as P
    import rl.runs.folder as F

    # iteration: starts (falls, tracking error, vx gain, wz gain); the schedule tracks alike, no fall
    table = {0: (0, 0.0, 1.0, 1.0), 300: (0, 0.3, 0.86, 0.95), 400: (0, 0.5, 0.93, 0.91), 500: (1, 0.2, 1.0, 1.0),
             600: (0, 0.6, 0.95, 0.92)}
    found = [(it, tmp_path / f"model_{it}.pt") for it in sorted(table)]
    monkeypatch.setattr(F, "checkpoints", lambda run: found)
    monkeypatch.setattr(P, "evaluate_box", lambda robot, lib, run, envs, checkpoint: (report(0.02, 0.05, 0), None))

    def starts(robot, lib, run, probe):
        def result(path):
            falls, error, gx, gw = table[int(path.stem.split("_")[1])]
            return S.StartsResult(falls=falls, starts=800, tracking_error=error, vx_gain=gx, wz_gain=gw)

        return result

    monkeypatch.setattr(S, "_starts_evaluator", starts)
    # by the box: no fall, then the best tracking: 300 (0.3), though its vx gain is 0.86
    assert S.select_checkpoint(None, None, tmp_path, mode="box").iteration == 300
    # by the gains: 400 and 600 are within the band with no fall; 400 tracks better; 500 fell
    sel = S.select_checkpoint(None, None, tmp_path, mode="gains")
    assert sel.iteration == 400 and sel.mode == "gains"
    d = sel.to_dict()
    assert "gains outside 0.9-1.1" in d["rank"] and d["candidates"][0]["starts"]["vx_gain"] == 0.86
    keys = sorted(sel.candidates, key=S.gains_rank_key)
    assert [c.iteration for c in keys] == [400, 600, 300, 500]
