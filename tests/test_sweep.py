"""Sweeps (rl.sweeps.sweep, rl.sweeps.report, `gaitref sweep`): the spec, the runner, resuming, Ray, the report."""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from rl.sweeps.sweep import BEST_DM, SweepError, parse_sweep, read_sweep, run_state, run_sweep, train_config

TINY = """
robot = "mos"
samples = 192
envs = 16
steps = 4
hidden = [8, 8]
eval_interval = 1
save_interval = 1
eval_seconds = 0.5
final_eval_seconds = 0.5
[references.r]
vx = 0.4
cycles = 3
[tasks.t]
reference = "r"
target = [0.4, 0.0, 0.0]
weightings = {weightings}
"""


def tiny(weightings: str = '["ada", "dm0.5"]', extra: str = "") -> str:
    return TINY.replace("{weightings}", weightings) + extra


def write_spec(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "sweep.toml"
    p.write_text(text)
    return p


def rows(run: Path) -> list[dict[str, str]]:
    return list(csv.DictReader((run / "progress.csv").open()))


def test_the_paper_grid_is_23_runs_plus_4_second_seeds():
    spec = read_sweep(Path(__file__).parents[1] / "examples" / "paper_grid.toml")
    first = [r for r in spec.runs if r.seed == 1]
    assert len(first) == 23
    by_task = {t: sorted(r.weighting for r in first if r.task.name == t) for t in ("1.1", "1.2", "1.3", "2.2", "2.3")}
    assert by_task["1.1"] == by_task["1.2"] == by_task["1.3"] == ["ada", "dm0.2", "dm0.5", "dm0.8", "ni"]
    assert by_task["2.2"] == by_task["2.3"] == ["ada", "dm0.2", "dm0.5", "dm0.8"]
    targets = {r.task.name: r.task.target for r in first}
    assert targets == {"1.1": (0.4, 0, 0), "1.2": (0.6, 0, 0), "1.3": (0.5, 0.2, -1.0), "2.2": (0.6, 0, 0),
                       "2.3": (0.6, 0, 0)}
    refs = {r.task.name: spec.references[r.task.reference]["vx"] for r in first}
    assert refs == {"1.1": 0.4, "1.2": 0.4, "1.3": 0.4, "2.2": 0.15, "2.3": -0.4}
    from rl.tasks import PAPER_TASKS  # the sweep file and the library's one statement of the tasks agree

    assert {t: (p.reference_vx, p.target) for t, p in PAPER_TASKS.items()} == {t: (refs[t], targets[t]) for t in refs}
    second = [(r.task.name, r.weighting) for r in spec.runs if r.seed == 2]
    assert sorted(second) == [("1.1", "ada"), ("1.1", BEST_DM), ("2.3", "ada"), ("2.3", BEST_DM)]
    cfg = train_config(spec, first[0], threads=0)
    assert cfg.iterations * cfg.env.num_envs * cfg.ppo.num_steps_per_env >= spec.samples  # the budget, in samples
    assert (cfg.iterations - 1) * cfg.env.num_envs * cfg.ppo.num_steps_per_env < spec.samples
    assert cfg.preset == "default" and cfg.env.weighting == "ada"


def test_the_weighting_grid_is_issue_26s_24_runs_with_each_tasks_setting_and_minutes():
    spec = read_sweep(Path(__file__).parents[1] / "examples" / "weighting_grid.toml")
    assert len(spec.runs) == 24 and spec.until_walks
    assert {(r.task.name, r.weighting, r.seed) for r in spec.runs} == {
        (t, w, s) for t in ("1.2", "2.2", "2.3") for w in ("ada", "dm0.2", "dm0.5", "dm0.8") for s in (1, 2)}
    cfg = {r.task.name: train_config(spec, r, threads=0) for r in spec.runs if r.weighting == "dm0.5" and r.seed == 2}
    assert {t: r.task.minutes for r in spec.runs for t in [r.task.name]} == {"1.2": 10, "2.2": 10, "2.3": 20}
    assert all(c.ppo.desired_kl == 0.06 and c.env.weighting == "dm0.5" and c.seed == 2 for c in cfg.values())
    # the noise ceiling: 0.15 over 5-8 M samples, task 2.2's 0.05 over 3-5 M (docs/results/2026-12-23-ceiling/)
    assert {t: (c.ppo.final_noise_std, tuple(c.ppo.noise_decay_samples)) for t, c in cfg.items()} == {
        "1.2": (0.15, (5_000_000, 8_000_000)), "2.2": (0.05, (3_000_000, 5_000_000)),
        "2.3": (0.15, (5_000_000, 8_000_000))}
    assert cfg["2.2"].env.rewards.performance["lin_vel_fine"] == 0.375
    assert cfg["2.3"].env.clock == "steered" and cfg["1.2"].env.clock == cfg["2.2"].env.clock == "reference"
    assert cfg["1.2"].env.rewards == cfg["2.3"].env.rewards != cfg["2.2"].env.rewards
    assert cfg["2.2"].env.rewards.regularization["feet_slip"] == -1.0


def test_the_paper_preset_grid_runs_tasks_1_1_and_2_3_under_table_3_with_no_imitation():
    spec = read_sweep(Path(__file__).parents[1] / "examples" / "paper_preset_grid.toml")
    assert spec.preset == "paper" and spec.until_walks
    assert {(r.task.name, r.weighting, r.seed) for r in spec.runs} == {
        (t, w, 1) for t in ("1.1", "2.3") for w in ("ada", "dm0.2", "dm0.5", "dm0.8", "ni")}
    assert {r.task.name: r.task.minutes for r in spec.runs} == {"1.1": 10, "2.3": 20}  # the weighting grid's 2.3
    cfg = {r.task.name: train_config(spec, r, threads=0) for r in spec.runs if r.weighting == "ni"}
    from rl.presets import paper_config

    paper = paper_config()
    assert all(c.env.rewards == paper.env.rewards and c.env.action_offset == paper.env.action_offset
               and c.ppo.desired_kl == paper.ppo.desired_kl and c.env.weighting == "ni" for c in cfg.values())


@pytest.mark.parametrize(("text", "match"), [
    (tiny().replace("samples = 192", "samples = 0"), "samples"),
    (tiny() + "\nbogus = 1\n", "unknown key 'bogus'"),
    (tiny('["ada", "dm7"]'), "unknown weighting 'dm7'"),
    (tiny().replace('reference = "r"', 'reference = "nope"'), "must name one of"),
    (tiny().replace("target = [0.4, 0.0, 0.0]", "target = [0.4]"), "target must be"),
    (tiny().replace("vx = 0.4", "vx = 'fast'"), "must be a number"),
    (tiny('["ada", "ada"]'), "listed twice"),
    (tiny(extra='\n[[extra]]\ntask = "zz"\n'), "extra\\[0\\].task"),
    ("robot = [", "not valid TOML"),
    (tiny().replace("final_eval_seconds = 0.5", "final_eval_seconds = 0"), "final_eval_seconds"),
    (tiny().replace("eval_seconds = 0.5\n", "eval_seconds = 'long'\n", 1), "eval_seconds"),
    (tiny() + "[train]\ndesired_kll = 0.06\n", "train: unknown key 'desired_kll'"),
    (tiny() + "[train]\ndesired_kl = -1\n", "train: .*desired_kl"),
    (tiny().replace("hidden = [8, 8]", "hidden = [8, 8]\ntrain = 3"), "train must be a table"),
    (tiny() + '[tasks.t.train]\nclock = "sometimes"\n', "tasks.t.train: clock must be one of"),
    (tiny() + '[tasks.t.train.rewards.performance]\nlin_vell = 1.0\n', "unknown term 'lin_vell'"),
    (tiny() + '[tasks.t.train]\nclock_rate_range = [1.3, -1.3]\n', "clock_rate_range"),
])
def test_bad_sweep_files_are_one_error_naming_the_problem(tmp_path, text, match):
    with pytest.raises(SweepError, match=match):
        parse_sweep(text, tmp_path)


def test_train_tables_set_every_run_of_their_scope_and_a_task_overrides_the_sweep_key_by_key(tmp_path):
    text = tiny() + ("[train]\ndesired_kl = 0.06\nnoise_decay_samples = [5_000_000, 8_000_000]\n"
                     "final_noise_std = 0.15\n[train.rewards.performance]\nlin_vel = 0.75\nlin_vel_coarse = 0.25\n")
    text += ('[tasks.u]\nreference = "r"\ntarget = [-0.2, 0.0, 0.0]\nweightings = ["ada"]\n'
             '[tasks.u.train]\ndesired_kl = 0.02\nclock = "steered"\nclock_rate_range = [-1.3, 1.3]\n'
             '[tasks.u.train.rewards.other]\nfell = -10.0\n')
    spec = parse_sweep(text, tmp_path)
    cfg = {r.name: train_config(spec, r, threads=0) for r in spec.runs}
    assert set(cfg) == {"t_ada_s1", "t_dm0.5_s1", "u_ada_s1"}
    for name in ("t_ada_s1", "t_dm0.5_s1"):
        c = cfg[name]
        assert (c.ppo.desired_kl, c.ppo.final_noise_std, c.ppo.noise_decay_samples) == (0.06, 0.15, (5e6, 8e6))
        assert c.env.rewards.performance == {"lin_vel": 0.75, "lin_vel_coarse": 0.25} and c.env.clock == "reference"
    assert cfg["t_dm0.5_s1"].env.weighting == "dm0.5" and cfg["t_ada_s1"].env.weighting == "ada"
    u = cfg["u_ada_s1"]
    assert (u.ppo.desired_kl, u.ppo.final_noise_std) == (0.02, 0.15)  # its own key, the sweep's others
    assert u.env.clock == "steered" and u.env.clock_rate_range == (-1.3, 1.3) and u.env.target == (-0.2, 0.0, 0.0)
    assert u.env.rewards.other == {"fell": -10.0} and u.env.rewards.performance == {"lin_vel": 0.75,
                                                                                    "lin_vel_coarse": 0.25}
    plain = train_config(parse_sweep(tiny(), tmp_path), parse_sweep(tiny(), tmp_path).runs[0], threads=0)
    assert plain.ppo.desired_kl != 0.06 and plain.env.rewards != cfg["t_ada_s1"].env.rewards  # the preset's


def test_all_problems_of_a_sweep_file_at_once(tmp_path):
    text = tiny('["ada", "dm7"]').replace("samples = 192", "samples = -1") + "\nbogus = 1\n"
    with pytest.raises(SweepError) as e:
        parse_sweep(text, tmp_path)
    assert "samples" in str(e.value) and "dm7" in str(e.value) and "bogus" in str(e.value)


@pytest.mark.slow
def test_sweep_runs_every_run_skips_finished_ones_and_picks_the_best_dm(tmp_path):
    extra = '\n[[extra]]\ntask = "t"\nweighting = "best-dm"\nseeds = [2]\n'
    spec = parse_sweep(tiny('["ada", "dm0.2", "dm0.5"]', extra), tmp_path)
    out = tmp_path / "sw"
    results = run_sweep(spec, out)
    best = max(("dm0.2", "dm0.5"), key=lambda w: max(float(r["performance"]) for r in rows(out / "runs" /
                                                                                         f"t_{w}_s1")))
    assert [r["name"] for r in results] == ["t_ada_s1", "t_dm0.2_s1", "t_dm0.5_s1", f"t_{best}_s2"]
    for r in results:
        run = out / "runs" / r["name"]
        assert run_state(run) == "done"
        assert [int(x["iteration"]) for x in rows(run)] == [0, 1, 2]  # 192 samples = 3 iterations of 16 x 4
        cfg = json.loads((run / "config.json").read_text())["train"]
        assert cfg["env"]["weighting"] == r["name"].split("_")[1] and cfg["seed"] == int(r["name"][-1])
        ev = json.loads((run / "final_eval.json").read_text())
        assert ev["seconds"] == 0.5 and ev["envs"] == 16 and "mechanical_power_w" in ev  # final_eval_seconds
    assert (out / "sweep.toml").read_text() == spec.text
    stamps = {p: p.stat().st_mtime_ns for p in out.rglob("progress.csv")}
    again = run_sweep(spec, out)  # everything done: nothing retrained
    assert [r["before"] for r in again] == ["done"] * 4
    assert {p: p.stat().st_mtime_ns for p in out.rglob("progress.csv")} == stamps


def test_an_interrupted_sweep_resumes_the_interrupted_run_for_the_rest_of_its_budget(tmp_path):
    from gaitref.errors import Interrupted

    spec = parse_sweep(tiny('["ada"]').replace("samples = 192", "samples = 320"), tmp_path)  # 5 iterations
    out = tmp_path / "sw"

    def ctrl_c(row, done, total):
        if done == 2:
            raise KeyboardInterrupt

    with pytest.raises(Interrupted):
        run_sweep(spec, out, on_iteration=ctrl_c)
    run = out / "runs" / "t_ada_s1"
    assert run_state(run) == "partial"
    assert [int(x["iteration"]) for x in rows(run)] == [0, 1]
    (res,) = run_sweep(spec, out)
    assert res["before"] == "partial" and run_state(run) == "done"
    assert [int(x["iteration"]) for x in rows(run)] == [0, 1, 2, 3, 4]


@pytest.mark.slow
def test_a_run_folder_without_checkpoint_starts_over_and_a_trained_run_is_only_evaluated(tmp_path):
    spec = parse_sweep(tiny('["ada", "dm0.5"]'), tmp_path)
    out = tmp_path / "sw"
    run_sweep(spec, out, only="t_ada_*")
    ada = out / "runs" / "t_ada_s1"
    (ada / "final_eval.json").unlink()  # stopped after its export, before the evaluation
    junk = out / "runs" / "t_dm0.5_s1"
    junk.mkdir()
    (junk / "progress.csv").write_text("garbage")  # killed before its first checkpoint
    assert run_state(ada) == "trained" and run_state(junk) == "new"
    stamp = (ada / "progress.csv").stat().st_mtime_ns
    before = [r["before"] for r in run_sweep(spec, out)]
    assert before == ["trained", "new"]
    assert (ada / "progress.csv").stat().st_mtime_ns == stamp and (ada / "final_eval.json").exists()
    assert [int(x["iteration"]) for x in rows(junk)] == [0, 1, 2]


def test_a_sweep_folder_is_only_resumed_with_its_own_spec(tmp_path):
    out = tmp_path / "sw"
    spec = parse_sweep(tiny('["ada"]'), tmp_path)
    run_sweep(spec, out)
    other = parse_sweep(tiny('["ada"]').replace("vx = 0.4", "vx = 0.3"), tmp_path)
    with pytest.raises(SweepError, match="another sweep file"):
        run_sweep(other, out)
    with pytest.raises(SweepError, match="no run of the sweep matches"):
        run_sweep(spec, out, only="x*")
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "file").write_text("x")
    with pytest.raises(SweepError, match="not a sweep folder"):
        run_sweep(spec, tmp_path / "full")


@pytest.mark.slow
def test_cli_sweep_run_status_report_and_errors(tmp_path, cli):
    spec = write_spec(tmp_path, tiny('["ada", "ni"]'))
    out = tmp_path / "sw"
    code, text, err = cli(["sweep", "run", spec, "--out", out])
    assert code == 0, err
    assert "2 runs finished" in text
    code, text, _ = cli(["sweep", "status", out])
    assert code == 0 and "t_ada_s1  done" in text and "t_ni_s1   done" in text
    rep = tmp_path / "report"
    res = subprocess.run([sys.executable, "-m", "gaitref_cli.main", "sweep", "report", str(out), "--out", str(rep)],
                         capture_output=True, text=True, env={**os.environ, "MUJOCO_GL": "egl"})  # GL before MuJoCo
    assert res.returncode == 0, res.stderr
    md = (rep / "reproduction.md").read_text()
    assert "| t_ada_s1 | did not walk |" in md and "| t_ni_s1 |" in md
    assert "192 samples per run" in md and "2 of the sweep's 2 runs finished" in md
    assert "the sweep in `../sw` (relative to this file" in md  # the report names the folder it reports
    for f in ("reproduction_curves_other.png", "reproduction_weights.png", "reproduction_filmstrip_ada.png",
              "reproduction_filmstrip_ni.png"):
        assert (rep / f).stat().st_size > 5_000, f
        assert f"]({f})" in md
    for argv, match in ((["sweep", "run", tmp_path / "none.toml", "--out", out], "does not exist"),
                        (["sweep", "status", rep], "not a sweep folder"),
                        (["sweep", "report", rep, "--out", rep], "not a sweep folder")):
        code, _, err = cli(argv)
        assert code == 2 and match in err and len(err.strip().splitlines()) == 1


def test_report_claims_are_judged_from_the_runs():
    from rl.sweeps.report import RunResult, claims

    def run(task, w, seed, perf, *, step_hz=3.3, clearance=0.03, falls=0, vx=0.4):
        n, h = 20, 10
        prog = {"samples": [float(i) for i in range(n)], "performance": [perf] * n, "imitation": [0.3] * n,
                "omega_mean": [0.2] * h + [0.9] * h, "imitation_step": [0.5] * h + [0.3] * h,
                "performance_step": [0.5] * n, "wall_s": [1.0] * n}
        ev = {"achieved": [vx, 0.0, 0.0], "target": [0.4, 0.0, 0.0], "falls": falls, "envs": 16,
              "step_frequency_hz": step_hz, "reference_step_frequency_hz": 3.33, "swing_clearance_m": clearance,
              "reference_swing_height_m": 0.04, "imitation_rms_rad": 0.1}
        return RunResult(f"{task}_{w}_s{seed}", task, w, seed, prog, ev, None, Path("."))

    results = [run("1.1", "ada", 1, 0.7), run("1.1", "dm0.2", 1, 0.3), run("1.1", "dm0.5", 1, 0.5),
               run("1.1", "dm0.8", 1, 0.4), run("1.1", "ni", 1, 0.6, step_hz=12.0, clearance=0.005),
               run("2.2", "ada", 1, 0.6), run("2.2", "dm0.2", 1, 0.2), run("2.2", "dm0.5", 1, 0.3),
               run("2.2", "dm0.8", 1, 0.55, vx=0.1), run("2.3", "ada", 1, 0.65), run("2.3", "dm0.2", 1, 0.3),
               run("2.3", "dm0.5", 1, 0.35), run("2.3", "dm0.8", 1, 0.4)]
    def verdict(found, start):
        (v,) = [c.verdict for c in found if c.text.startswith(start)]
        return v

    found = claims(results)
    assert verdict(found, "AdaMimic outperforms the DeepMimic formulation") == "holds"
    assert verdict(found, "The best DeepMimic weight changes") == "holds"
    assert verdict(found, "Without imitation (NI)") == "holds"
    # where Ada's policy steps off the reference's rhythm too (nothing walks), NI stepping off it proves nothing
    standing = [run("1.1", "ada", 1, 0.3, step_hz=0.0), *results[1:]]
    nothing = next(c for c in claims(standing) if c.text.startswith("Without imitation"))
    assert nothing.verdict == "inconclusive" and "left out: 1.1" in nothing.evidence
    assert verdict(found, "Imitation is encouraged first") == "holds"
    assert verdict(found, "A Performance above 0.5") == "inconclusive"  # dm0.8 on 2.2: Performance 0.55 at vx 0.1
    # a second seed of Ada far from the first makes the comparison fall within the noise
    noisy = [*results, run("1.1", "ada", 2, 0.1), run("2.2", "ada", 2, 0.0), run("2.3", "ada", 2, 0.0)]
    assert verdict(claims(noisy), "AdaMimic outperforms") == "inconclusive"
    worse = [run(r.task, r.weighting, 1, 0.0) if r.weighting == "ada" else r for r in results]
    assert verdict(claims(worse), "AdaMimic outperforms") == "does not hold"
    assert verdict(claims(results[:5]), "AdaMimic outperforms") == "inconclusive"  # one task is too few
    walked = [replace(r, stable={"samples": 1e6 if r.weighting == "ada" else 2e6, "wall_s": 1.0})
              for r in results]
    assert verdict(claims(walked), "Adaptive weighting learns to walk") == "holds"
    # judged by the stable walk: a first walk that did not hold does not count
    first_only = [replace(r, walked={"samples": 1e6, "wall_s": 1.0}) if r.weighting == "ada" else r for r in walked]
    first_only = [replace(r, stable=None) if r.weighting == "ada" else r for r in first_only]
    assert verdict(claims(first_only), "Adaptive weighting learns to walk") == "does not hold"
    # every seed counts: Ada's second seed not walking puts a fixed weight whose seeds both walk ahead
    two = [*walked, *(replace(r, name=r.name[:-1] + "2", seed=2, stable=None if r.weighting == "ada" else r.stable)
                      for r in walked)]
    assert verdict(claims(two), "Adaptive weighting learns to walk") == "does not hold"
    # sooner on one seed, later on the other: a tie on every task, not a win
    tied = [*walked, *(replace(r, name=r.name[:-1] + "2", seed=2,
                               stable={"samples": 3e6 if r.weighting == "ada" else 2e6, "wall_s": 1.0})
                       for r in walked)]
    assert verdict(claims(tied), "Adaptive weighting learns to walk") == "inconclusive"
    assert "tied on 3 of 3 tasks" in next(c.evidence for c in claims(tied) if c.text.startswith("Adaptive"))
    # runs stopped at their first stable walk: the best fixed weight is the one that walks stably first
    assert verdict(claims(walked), "The best DeepMimic weight changes") == "holds"  # by final Performance
    same = [replace(r, stable={"samples": 2e6, "wall_s": 1.0}) if r.weighting == "dm0.5" else
            replace(r, stable=None) if r.weighting in ("dm0.2", "dm0.8") else r for r in walked]
    by_walk = claims(same, until_walks=True)
    assert verdict(by_walk, "The best DeepMimic weight changes") == "does not hold"
    assert "1.1 DM0.5, 2.2 DM0.5, 2.3 DM0.5" in next(c.evidence for c in by_walk if c.text.startswith("The best"))


def test_the_report_names_each_tasks_settings_and_its_stable_walks(tmp_path):
    from rl.sweeps.report import RunResult, markdown

    text = (tiny().replace("samples = 192", "samples = 192\nuntil_walks = true").replace(
        'weightings = ["ada", "dm0.5"]', 'weightings = ["ada", "dm0.5"]\nminutes = 10')
        + '[train]\ndesired_kl = 0.06\n[tasks.t.train.rewards.performance]\nlin_vel = 0.9\n')
    spec = parse_sweep(text, tmp_path)
    ev = {"achieved": [0.4, 0.0, 0.0], "target": [0.4, 0.0, 0.0], "falls": 0, "envs": 16, "step_frequency_hz": 3.3,
          "reference_step_frequency_hz": 3.33, "swing_clearance_m": 0.03, "reference_swing_height_m": 0.04,
          "imitation_rms_rad": 0.1, "double_support_fraction": 0.2, "mean_abs_torque_nm": 1.0}
    prog = {"samples": [1e6, 2e6], "performance": [0.5] * 2, "imitation": [0.3] * 2, "omega_mean": [0.5] * 2,
            "imitation_step": [0.3] * 2, "performance_step": [0.5] * 2, "wall_s": [60.0, 120.0]}
    results = [RunResult("t_ada_s1", "t", "ada", 1, prog, ev, {"samples": 1e6, "wall_s": 60.0}, tmp_path,
                         stable={"samples": 2e6, "wall_s": 120.0}),
               RunResult("t_dm0.5_s1", "t", "dm0.5", 1, prog, ev, None, tmp_path)]
    md = markdown(spec, results, [], str(tmp_path))
    assert "stopped at the first stable walk" in md and "or its task's minutes" in md
    assert "- Task t: at most 10 min per run, desired_kl 0.06, rewards.performance {\"lin_vel\" 0.9}" in md
    assert "| t_ada_s1 | 1.00 M / 60 s | 2.00 M / 120 s |" in md and "| t_dm0.5_s1 | did not walk | - |" in md
    assert "used 2.0-2.0 M" in md  # the samples the runs used, not the budget they did not reach
    assert "residual actions around the reference" in md and "NI (w^P = 1, no r^I) starts from the reference" in md
    paper = markdown(parse_sweep('preset = "paper"\n' + text, tmp_path), results, [], str(tmp_path))
    assert "`paper` preset: Table 3's rewards" in paper and "NI** is the paper's" in paper
    assert "residual actions around the reference" not in paper  # the default preset's differences are not claimed


@pytest.mark.slow
def test_ray_distributes_two_tiny_runs_on_a_local_instance(tmp_path):
    ray = pytest.importorskip("ray")
    spec = parse_sweep(tiny('["ada", "dm0.5"]').replace('hidden = [8, 8]', 'hidden = [8, 8]\nthreads = 1'), tmp_path)
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        results = run_sweep(spec, tmp_path / "sw", ray="local")
        pids = {r["name"]: r.get("pid") for r in results}
    finally:
        ray.shutdown()
    assert [r["name"] for r in results] == ["t_ada_s1", "t_dm0.5_s1"]
    assert all(run_state(tmp_path / "sw" / "runs" / n) == "done" for n in pids)
    assert all(p is not None and p != os.getpid() for p in pids.values())  # each ran in a Ray worker
