"""Command sampling by tracking (rl.env.command_focus, EnvConfig.command_sampling = "focus")."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from gaitref.authoring import library as L
from gaitref.errors import ConfigError
from rl.config import EnvConfig
from rl.env import command_focus as F
from rl.env.mimic import MimicEnv
from rl.evaluation.box import TrackingCriterion

LO, HI = np.array([-0.3, -0.15, -0.8]), np.array([0.5, 0.15, 0.8])


def test_the_bounds_are_the_maps():
    crit = TrackingCriterion()
    assert (F.VX_BOUND, F.WZ_BOUND) == (crit.vx_error, crit.wz_error)


def test_cells_cover_the_box_and_a_fixed_axis_has_one():
    f = F.TrackingFocus(LO, HI, focus=1.0)
    assert f.cells == F.CELLS and len(f.tracked) == np.prod(F.CELLS)
    corners = np.array([LO, HI, [0.5 + 1, 0, 0], [-1.0, -1.0, -1.0]])
    k = f.cell_of(corners)
    assert k[0] == 0 and k[1] == len(f.tracked) - 1 and k[3] == 0  # beyond an edge: the edge's cell
    flat = F.TrackingFocus(np.array([0.0, 0.0, -0.5]), np.array([0.4, 0.0, 0.5]), focus=1.0)
    assert flat.cells == (F.CELLS[0], 1, F.CELLS[2])
    c = flat.sample(np.random.default_rng(0), 500)
    assert np.all(c[:, 1] == 0.0)


def test_sampling_is_uniform_until_cells_differ_and_then_leans_to_the_untracked_within_the_bound():
    rng = np.random.default_rng(1)
    f = F.TrackingFocus(LO, HI, focus=1.0)
    np.testing.assert_allclose(f.probabilities(), 1 / len(f.tracked))
    c = f.sample(rng, 20_000)
    assert np.all((c >= LO) & (c <= HI))
    counts = np.bincount(f.cell_of(c), minlength=len(f.tracked))
    assert counts.min() > 0.6 * counts.mean()  # about uniform over the cells
    # every forward cell tracks always, every backward one never
    fwd = np.array([[x, 0.0, 0.0] for x in np.linspace(0.02, 0.5, 40)])
    back = np.array([[x, 0.0, 0.0] for x in np.linspace(-0.3, -0.12, 40)])
    for _ in range(200):
        f.record(fwd, np.ones(len(fwd), dtype=bool))
        f.record(back, np.zeros(len(back), dtype=bool))
    p = f.probabilities()
    assert p[f.cell_of(back)].min() == pytest.approx(2 * p[f.cell_of(fwd)].max(), rel=1e-3)  # 1 + focus = 2 times
    assert p.max() / p.min() <= 2.0 + 1e-9
    assert 0 < f.mastery < 1 and f.segments.sum() == 200 * (len(fwd) + len(back))
    c = f.sample(rng, 40_000)
    tracked = np.isin(f.cell_of(c), f.cell_of(fwd))
    n = len(set(f.cell_of(fwd)))
    assert np.mean(tracked) == pytest.approx(n / (n + 2 * (len(p) - n)), rel=0.15)  # half their uniform share


def test_a_segment_tracks_within_both_bounds_without_a_fall_and_after_a_scored_step():
    err = np.array([[0.07 * 10, 0.1 * 10], [0.09 * 10, 0.0], [0.0, 0.25 * 10], [0.0, 0.0], [0.0, 0.0],
                    [-0.07 * 10, -0.19 * 10], [-0.09 * 10, 0.0]])  # sums of signed errors over the steps
    steps = np.array([10, 10, 10, 10, 0, 10, 10])
    fell = np.array([False, False, False, True, False, False, False])
    np.testing.assert_array_equal(F.segment_tracked(fell, err, steps), [True, False, False, False, False, True, False])
    sway = np.tile([0.3, -0.3], 10)  # a velocity swaying about the command through the gait cycle tracks it
    assert F.segment_tracked(np.array([False]), np.array([[sway.sum(), 0.0]]), np.array([len(sway)]))[0]


@pytest.fixture(scope="module")
def lib(mos):
    return L.build_library(mos, L.parse_grid("vx=-0.2:0.4:0.2,vy=0:0:0.1,wz=-0.5:0.5:0.5"), workers=1)


def _env(mos, lib, n, **kw):
    cfg = EnvConfig(num_envs=n, commands=((-0.2, 0.4), (0.0, 0.0), (-0.5, 0.5)), target=(0.2, 0.0, 0.0),
                    action_offset="reference", command_sampling="focus", zero_command_fraction=0.0, **kw)
    return MimicEnv(mos, lib, cfg, seed=4)


def test_every_command_segment_is_scored_into_its_cell_once_it_ends(mos, lib):
    import torch

    env = _env(mos, lib, 8, command_resample_s=1.2, command_focus=3.0)
    f = env.box.focus
    assert f.focus == 3.0 and f.cells == (F.CELLS[0], 1, F.CELLS[2])
    env.reset_envs(np.arange(8))
    first = env.commands.copy()
    for _ in range(int(round(1.2 / env.dt))):  # 60 steps: each first segment ends, by its time or a fall
        env.step(torch.zeros(8, env.num_actions))
    assert f.segments.sum() >= 8
    for c in f.cell_of(first):
        assert f.segments[c] >= 1
    assert uniform_has_no_focus(mos, lib)


def uniform_has_no_focus(mos, lib) -> bool:
    cfg = EnvConfig(num_envs=4, commands=((-0.2, 0.4), (0.0, 0.0), (-0.5, 0.5)), target=(0.2, 0.0, 0.0),
                    action_offset="reference")
    return MimicEnv(mos, lib, cfg, seed=4).box.focus is None


def test_a_segment_scores_its_mean_error_after_settling_and_held_commands_score_nothing(mos, lib):
    import torch

    env = _env(mos, lib, 4, command_resample_s=2.0)
    f = env.box.focus
    env.reset_envs(np.arange(4))
    ids = np.arange(4)
    env._segment_error[:] = [[-0.05 * 20, 0.1 * 20], [0.2 * 20, 0.0], [0.0, 0.0], [0.0, 0.0]]
    env._segment_steps[:] = [20, 20, 20, 0]
    cells = f.cell_of(env.commands)
    env._end_segments(ids, np.array([False, False, True, False]))
    expected = {}  # cell -> running share after the segments recorded there, in order
    for c, t, kept in zip(cells, (1.0, 0.0, 0.0, None), (True, True, True, False), strict=True):
        if kept:
            expected[c] = expected.get(c, 0.0) + F.EMA * (t - expected.get(c, 0.0))
    for c, v in expected.items():
        assert f.tracked[c] == pytest.approx(v)
    assert f.segments.sum() == 3  # the time-out before any scored step is left out
    assert not env._segment_steps.any() and not env._segment_error.any()
    env.hold_commands(np.array([0.2, 0.0, 0.0]))  # an evaluation: nothing is scored
    for _ in range(int(round(2.5 / env.dt))):
        env.step(torch.zeros(4, env.num_actions))
    assert f.segments.sum() == 3


def test_config_and_cli_refuse_bad_sampling(tmp_path, cli, mos_ref_04):
    with pytest.raises(ConfigError, match="command_sampling must be one of uniform, focus"):
        EnvConfig(commands=((0, 0.2), (0, 0), (0, 0)), target=(0.1, 0, 0), command_sampling="edges")
    with pytest.raises(ConfigError, match="command_focus"):
        EnvConfig(commands=((0, 0.2), (0, 0), (0, 0)), target=(0.1, 0, 0), command_focus=-1.0)
    for bad in (-0.1, 1.5, float("nan"), "half"):
        with pytest.raises(ConfigError, match="--command-edges"):
            EnvConfig(commands=((0, 0.2), (0, 0), (0, 0)), target=(0.1, 0, 0), command_edges=bad)
    # one reference: nothing to draw or reach
    for kw in ({"command_sampling": "focus"}, {"library_reach": "grid"}, {"command_edges": 0.25}):
        with pytest.raises(ConfigError, match="go with a command box"):
            EnvConfig(target=(0.1, 0, 0), **kw)
    from gaitref.authoring import reference

    ref = reference.save(mos_ref_04, tmp_path / "ref.npz")
    for argv, match in ((["--command-sampling", "focus"], "--command-sampling goes with --commands"),
                        (["--command-focus", "2"], "--command-focus goes with --commands"),
                        (["--command-edges", "0.2"], "--command-edges goes with --commands")):
        code, _, err = cli(["train", ref, *argv, "--out", tmp_path / "x", "--iterations", "1", "--envs", "4"])
        assert code == 2 and match in err and len(err.strip().splitlines()) == 1, err


def test_focus_state_round_trips_and_refuses_another_box():
    f = F.TrackingFocus(np.array([-0.3, -0.1, -0.8]), np.array([0.5, 0.1, 0.8]), focus=1.0)
    f.record(np.array([[0.45, 0.0, 0.0], [-0.25, 0.05, 0.7]]), np.array([True, False]))
    g = F.TrackingFocus(f.lo, f.hi, focus=1.0)
    g.load_state(f.state())
    np.testing.assert_array_equal(g.tracked, f.tracked)
    np.testing.assert_array_equal(g.segments, f.segments)
    other = F.TrackingFocus(f.lo, f.hi, focus=1.0, cells=(4, 3, 5))
    for bad, match in ((f.state(), "cells"), ({"cells": [8, 3, 5]}, "not a command-focus state"),
                       ({**f.state(), "tracked": [2.0] * len(f.tracked)}, "outside")):
        with pytest.raises(ValueError, match=match):
            (other if match == "cells" else g).load_state(bad)


def test_a_resumed_run_continues_the_focus_from_its_checkpoint(tmp_path, mos, lib):
    """The checkpoints hold the focus's cell scores; --resume loads them instead of starting uniform again."""
    from rl.config import PPOConfig, TrainConfig
    from rl.runs.folder import read_checkpoint
    from rl.training.loop import train

    env = EnvConfig(num_envs=8, threads=1, commands=((-0.2, 0.4), (0.0, 0.0), (-0.5, 0.5)), target=(0.2, 0.0, 0.0),
                    action_offset="reference", command_sampling="focus", command_resample_s=1.1,
                    zero_command_fraction=0.0)
    cfg = TrainConfig(env=env, iterations=2, save_interval=1, eval_envs=2, eval_seconds=0.2,  # 1.28 s of steps
                      ppo=PPOConfig(num_steps_per_env=32, actor_hidden=(8,), critic_hidden=(8,)))
    run = tmp_path / "run"
    train(mos, lib, cfg, run, notify=lambda m: None)
    saved = read_checkpoint(run / "checkpoints" / "model_1.pt")["command_focus"]
    assert sum(saved["segments"]) > 0 and list(saved["cells"]) == [F.CELLS[0], 1, F.CELLS[2]]
    said = []
    train(mos, lib, replace(cfg, iterations=1), run, resume=True, notify=said.append)
    assert any("focus continues" in m and f"over {sum(saved['segments'])} segments" in m for m in said), said
    again = read_checkpoint(run / "checkpoints" / "model_2.pt")["command_focus"]
    assert sum(again["segments"]) > sum(saved["segments"])
