"""The target curriculum: commands on the line from the reference's velocity to the target."""

from __future__ import annotations

import csv
from dataclasses import replace

import numpy as np
import pytest

from gaitref.authoring import reference
from gaitref.authoring.gait import GaitParams
from gaitref.errors import ConfigError
from rl.config import EnvConfig, PPOConfig, TrainConfig
from rl.env.curriculum import TargetCurriculum


def test_commands_run_from_the_reference_velocity_to_the_target():
    cur = TargetCurriculum(start=(-0.4, 0.0, 0.0), target=(0.6, 0.2, -1.0))
    assert np.allclose(cur.command(0.0), [-0.4, 0.0, 0.0])
    assert np.allclose(cur.command(1.0), [0.6, 0.2, -1.0])
    assert np.allclose(cur.command(0.5), [0.1, 0.1, -0.5])
    assert np.allclose(cur.command(7.0), cur.command(1.0)) and np.allclose(cur.command(-1.0), cur.command(0.0))


def test_progress_advances_only_when_the_robots_track_the_current_command():
    """One increment per tracked iteration, by the walking criterion's tolerances (max(0.05, 10 %), 0.15 rad/s),
    in the components the curriculum moves."""
    cur = TargetCurriculum(start=(-0.4, 0.0, 0.0), target=(0.6, 0.0, 0.0), increment=0.1)
    assert cur.advance(0.0, (-0.36, 0.0, 0.0)) == pytest.approx(0.1)  # within 0.05 of -0.4
    assert cur.advance(0.0, (-0.34, 0.0, 0.0)) == 0.0  # 0.06 off
    assert cur.advance(0.0, (-0.4, 0.3, 0.5)) == pytest.approx(0.1)  # vy, wz are not moved: the evaluation judges them
    assert cur.advance(0.5, (0.1, 0.0, 0.0)) == pytest.approx(0.6)  # the command at 0.5 is +0.1
    turn = TargetCurriculum(start=(0.4, 0.0, 0.0), target=(0.5, 0.2, -1.0), increment=0.5)
    assert turn.advance(0.0, (0.4, 0.0, 0.0)) == 0.5
    assert turn.advance(0.5, (0.45, 0.1, -0.5)) == 1.0
    assert turn.advance(0.5, (0.45, 0.16, -0.5)) == 0.5  # side-step 0.06 off
    assert turn.advance(0.5, (0.45, 0.1, -0.66)) == 0.5  # turning 0.16 too fast
    assert cur.advance(0.95, (0.55, 0.0, 0.0)) == 1.0 and cur.advance(1.0, (0.6, 0.0, 0.0)) == 1.0
    with pytest.raises(ConfigError, match="increment"):
        TargetCurriculum(start=(0, 0, 0), target=(1, 0, 0), increment=0.0)


def test_with_a_lead_the_command_advances_while_it_runs_at_most_that_far_ahead():
    """lead 0.28 m/s: an iteration 0.2 m/s behind the command advances it (the criterion's 0.05 would not);
    0.3 behind, or ahead by 0.3 in the other direction, does not; every moved component counts, in its own unit."""
    cur = TargetCurriculum(start=(-0.4, 0.0, 0.0), target=(0.6, 0.0, 0.0), increment=0.1, lead=0.28)
    strict = replace(cur, lead=0.0)
    assert cur.advance(0.3, (-0.3, 0.0, 0.0)) == pytest.approx(0.4)  # command -0.1, 0.2 behind
    assert strict.advance(0.3, (-0.3, 0.0, 0.0)) == pytest.approx(0.3)
    assert cur.advance(0.3, (-0.4, 0.0, 0.0)) == pytest.approx(0.3)  # 0.3 behind
    assert cur.advance(0.3, (0.2, 0.0, 0.0)) == pytest.approx(0.3)  # 0.3 beyond
    turn = TargetCurriculum(start=(0.4, 0.0, 0.0), target=(0.4, 0.0, -1.0), increment=0.5, lead=0.28)
    assert turn.advance(0.5, (0.0, 0.0, -0.25)) == 1.0  # vx is not moved; wz 0.25 rad/s behind -0.5
    assert turn.advance(0.5, (0.4, 0.0, -0.2)) == 0.5
    for bad in (-0.1, 2.5, float("nan")):
        with pytest.raises(ConfigError, match="lead"):
            TargetCurriculum(start=(0, 0, 0), target=(1, 0, 0), lead=bad)
        with pytest.raises(ConfigError, match="target_curriculum_lead"):
            EnvConfig(target_curriculum=True, target_curriculum_lead=bad)


def test_with_max_falls_the_command_waits_for_robots_that_stay_up():
    """max_falls 0.5: an iteration that tracks but had more than half of its finished episodes end in a fall leaves
    the command where it was; at or below half it advances; the default (1) never waits on falls."""
    cur = TargetCurriculum(start=(-0.4, 0.0, 0.0), target=(0.6, 0.0, 0.0), increment=0.1, lead=0.28, max_falls=0.5)
    assert cur.advance(0.3, (-0.3, 0.0, 0.0), fall_fraction=0.9) == pytest.approx(0.3)
    assert cur.advance(0.3, (-0.3, 0.0, 0.0), fall_fraction=0.5) == pytest.approx(0.4)
    assert cur.advance(0.3, (-0.5, 0.0, 0.0), fall_fraction=0.0) == pytest.approx(0.3)  # up, but 0.4 behind
    assert replace(cur, max_falls=1.0).advance(0.3, (-0.3, 0.0, 0.0), fall_fraction=1.0) == pytest.approx(0.4)
    for bad in (-0.1, 1.5, float("nan")):
        with pytest.raises(ConfigError, match="max_falls"):
            TargetCurriculum(start=(0, 0, 0), target=(1, 0, 0), max_falls=bad)
        with pytest.raises(ConfigError, match="--curriculum-max-falls"):
            EnvConfig(target_curriculum=True, target_curriculum_max_falls=bad)


def test_the_curriculum_needs_one_reference():
    with pytest.raises(ConfigError, match="one reference"):
        EnvConfig(target_curriculum=True, commands=((-0.2, 0.4), (0.0, 0.0), (0.0, 0.0)), target=(0.2, 0.0, 0.0))


def test_training_commands_the_curriculum_and_the_evaluation_the_target(tmp_path, mos, monkeypatch):
    """Iteration 0 commands the reference's velocity; a tracked iteration moves the next one's command one
    increment (5 %) of the way on; the periodic evaluation commands the target throughout; a resume goes on."""
    import rl.env.curriculum as C
    import rl.training.loop as T

    ref = reference.make_reference(mos, GaitParams.for_robot(mos.spec.gait_defaults, vx=-0.2, cycles=3))
    tracked = iter([False, True, True, True])
    monkeypatch.setattr(C.TargetCurriculum, "tracks", lambda self, achieved, progress, criterion=None: next(tracked))
    eval_commands = []
    real_eval = T.evaluate_walking

    def spy(env, policy, seconds, **kw):
        eval_commands.append(env.command.copy())
        return real_eval(env, policy, seconds, **kw)

    monkeypatch.setattr(T, "evaluate_walking", spy)
    cfg = TrainConfig(env=EnvConfig(num_envs=8, threads=1, target=(0.3, 0.0, 0.0), target_curriculum=True),
                      iterations=3, save_interval=100, eval_interval=1, eval_envs=2, eval_seconds=0.2,
                      ppo=PPOConfig(num_steps_per_env=4, actor_hidden=(8,), critic_hidden=(8,)))
    T.train(mos, ref, cfg, tmp_path / "run")
    rows = list(csv.DictReader((tmp_path / "run" / "progress.csv").open()))
    assert [float(r["command_vx"]) for r in rows] == pytest.approx([-0.2, -0.2, -0.175])
    assert [float(r["curriculum_progress"]) for r in rows] == pytest.approx([0.0, 0.05, 0.1])
    assert eval_commands and all(np.allclose(c, [0.3, 0.0, 0.0]) for c in eval_commands)
    # resuming goes on from the saved progress, not from the reference's velocity again
    T.train(mos, ref, replace(cfg, iterations=1), tmp_path / "run", resume=True)
    rows = list(csv.DictReader((tmp_path / "run" / "progress.csv").open()))
    assert float(rows[-1]["command_vx"]) == pytest.approx(-0.15)


def test_without_the_curriculum_progress_has_no_curriculum_columns():
    from rl.runs.folder import CURRICULUM_COLUMNS, progress_columns

    assert not set(CURRICULUM_COLUMNS) & set(progress_columns(TrainConfig()))
    on = replace(TrainConfig(), env=EnvConfig(target_curriculum=True))
    assert set(CURRICULUM_COLUMNS) <= set(progress_columns(on))


def test_the_fine_tracking_example_is_the_library_s_fine_tracking():
    """examples/fine_tracking.toml, given with --rewards, is rl.rewards.terms.with_fine_tracking of the default."""
    import tomllib
    from pathlib import Path

    from rl.presets import default_config
    from rl.rewards.terms import with_fine_tracking

    text = (Path(__file__).parents[1] / "examples" / "fine_tracking.toml").read_text()
    base = default_config().env.rewards
    assert base.with_groups(tomllib.loads(text)) == with_fine_tracking(base)
