"""Choosing the checkpoint a command-box run exports (rl.evaluation.selection, TrainConfig.select)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from gaitref.errors import ConfigError, GaitrefError
from rl.config import EnvConfig, TrainConfig
from rl.evaluation import selection as S
from rl.evaluation.box import ScheduleReport, TrackingCriterion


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


def test_select_schedule_needs_a_command_box():
    box = EnvConfig(commands=((0.0, 0.2), (0.0, 0.0), (0.0, 0.0)), target=(0.1, 0.0, 0.0))
    assert TrainConfig(env=box, select="schedule").select == "schedule"
    with pytest.raises(ConfigError, match="needs --commands"):
        TrainConfig(select="schedule")
    with pytest.raises(ConfigError, match="select must be one of last, schedule"):
        TrainConfig(env=box, select="best")
