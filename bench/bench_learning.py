"""Learning benchmark: time-to-walk on the paper's tasks, MOS, by the walking criterion of rl/evaluation/rollout.py.

Each run trains from a reference toward a target with a preset, evaluates the walking criterion
every ``eval_interval`` iterations, and stops at the first confirmed walk or at the budget. It
prints, per run, the wall time and the samples at which the policy first walked (or "did not
walk" with the last evaluation's failed checks), and the final deterministic evaluation.
Run one benchmark at a time, with nothing else on the machine: 2 cores are the budget. ``kill -TERM``
ends the current run after its iteration as its budget would (saved, exported, evaluated, recorded).

    python bench/bench_learning.py --tasks 1.1,1.2 --seeds 1,2            # the issue's targets
    python bench/bench_learning.py --tasks 1.3,2.2,2.3 --minutes 20
    python bench/bench_learning.py --tasks 1.1 --preset paper --minutes 10 # the paper's setting
    python bench/bench_learning.py --tasks 1.3 --fine-tracking --minutes 20  # sharper velocity kernels
    python bench/bench_learning.py --tasks 1.1 --ppo num_learning_epochs=3    # a PPO setting changed
    python bench/bench_learning.py --tasks 1.1 --env solver=pgs               # an environment setting changed
    python bench/bench_learning.py --robot g1 --tasks 1.1 --minutes 45        # another robot
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

#: The wall-clock budget [min] of each of the paper's tasks (rl.tasks.PAPER_TASKS) in the issues' targets.
BUDGET_MIN = {"1.1": 5.0, "1.2": 10.0, "1.3": 20.0, "2.2": 20.0, "2.3": 20.0}


def _overrides(dc, overrides: list[str], flag: str):
    """The dataclass ``dc`` with each ``NAME=VALUE`` of ``overrides`` applied to its simple fields (numbers,
    booleans, names, tuples of ints), the value parsed as the field's type."""
    from dataclasses import fields, replace

    from gaitref.errors import GaitrefError

    kinds = {f.name: type(getattr(dc, f.name)) for f in fields(dc)
             if isinstance(getattr(dc, f.name), (int, float, str, bool, tuple))}
    changes = {}
    for item in overrides:
        name, _, value = item.partition("=")
        if name not in kinds or not value:
            raise SystemExit(f"{flag} {item!r}: expected NAME=VALUE with NAME one of {', '.join(kinds)}")
        kind, current = kinds[name], getattr(dc, name)
        element = type(current[0]) if kind is tuple and current else int
        try:
            changes[name] = (value.lower() in ("1", "true", "yes")) if kind is bool else (
                tuple(element(v) for v in value.split(",")) if kind is tuple else kind(value))
        except ValueError as e:
            raise SystemExit(f"{flag} {item!r}: {e}") from None
    try:
        return replace(dc, **changes)
    except GaitrefError as e:
        raise SystemExit(f"{flag}: {e}") from None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--tasks", default="1.1,1.2", help="comma-separated task ids: " + ", ".join(BUDGET_MIN))
    ap.add_argument("--seeds", default="1", help="comma-separated seeds")
    ap.add_argument("--preset", default="default", choices=("default", "paper"))
    ap.add_argument("--weights", default="ada")
    ap.add_argument("--minutes", type=float, default=None, help="budget per run (default: the task's target)")
    ap.add_argument("--fine-tracking", action="store_true",
                    help="half of each velocity term's scale on its fine twin (rl.rewards.terms.with_fine_tracking)")
    ap.add_argument("--rewards", type=Path, default=None, metavar="FILE",
                    help="a TOML file of reward groups, each replacing the preset's (as gaitref train --rewards); "
                         "the run folder's name gets the file's stem")
    ap.add_argument("--no-stop", action="store_true", help="train for the whole budget even after walking")
    ap.add_argument("--ppo", action="append", default=[], metavar="NAME=VALUE",
                    help="override a PPOConfig field of the preset, e.g. --ppo num_learning_epochs=3 (repeatable; "
                         "the run folder's name gets the overrides)")
    ap.add_argument("--env", action="append", default=[], metavar="NAME=VALUE",
                    help="override an EnvConfig field of the preset, e.g. --env solver=pgs (repeatable)")
    ap.add_argument("--robot", default="mos", help="built-in robot (mos, g1) or a robot spec .toml; the tasks' "
                    "velocities are the paper's (MOS's) whatever the robot")
    ap.add_argument("--out", default="runs/bench_learning", help="folder for the run folders and references")
    args = ap.parse_args()

    import signal
    from dataclasses import replace

    from gaitref.authoring import reference
    from gaitref.authoring.gait import GaitParams
    from gaitref.defaults import VERDICT_SECONDS
    from gaitref.errors import GaitrefError
    from gaitref.robot import load_robot
    from gaitref.validate import read_toml
    from rl.evaluation.policy import evaluate
    from rl.presets import preset_config
    from rl.rewards.terms import with_fine_tracking
    from rl.tasks import PAPER_TASKS
    from rl.training.loop import train

    stop = {"asked": False}

    def _stop(signum: int, frame: object) -> None:  # SIGTERM: end the run after this iteration, as at its budget
        stop["asked"] = True
        print("SIGTERM: the run stops after this iteration (saved, exported and evaluated)", flush=True)

    signal.signal(signal.SIGTERM, _stop)
    robot = load_robot(args.robot)
    groups = read_toml(args.rewards, GaitrefError, "rewards file") if args.rewards is not None else None
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for task in args.tasks.split(","):
        ref_vx, target = PAPER_TASKS[task].reference_vx, PAPER_TASKS[task].target
        budget_min = args.minutes or BUDGET_MIN[task]
        prefix = "" if robot.spec.name == "mos" else f"{robot.spec.name}_"
        ref_path = out / f"{prefix}ref_vx{ref_vx:+.2f}.npz"
        if not ref_path.exists():
            reference.save(reference.make_reference(robot, GaitParams.for_robot(robot.spec.gait_defaults, vx=ref_vx)),
                           ref_path)
        ref = reference.load(ref_path, robot)
        for seed in (int(s) for s in args.seeds.split(",")):
            base = preset_config(args.preset)
            cfg = replace(base, env=replace(base.env, target=target, weighting=args.weights), seed=seed,
                          iterations=1_000_000)
            if args.fine_tracking:
                cfg = replace(cfg, env=replace(cfg.env, rewards=with_fine_tracking(cfg.env.rewards)))
            if groups is not None:
                cfg = replace(cfg, env=replace(cfg.env, rewards=cfg.env.rewards.with_groups(groups)))
            cfg = replace(cfg, ppo=_overrides(cfg.ppo, args.ppo, "--ppo"),
                          env=_overrides(cfg.env, args.env, "--env"))
            fine = ("_fine" if args.fine_tracking else "") + (f"_{args.rewards.stem}" if args.rewards else "")
            fine += "".join(f"_{o.replace('=', '')}" for o in args.ppo + args.env)
            run = out / f"{prefix}task{task}_{args.preset}{fine}_{args.weights}_seed{seed}"
            if run.exists():
                raise SystemExit(f"{run} exists: remove it or choose another --out")
            t0 = time.perf_counter()
            last: dict = {}

            def on_iteration(row: dict, done: int, total: int, last: dict = last, t0: float = t0, task: str = task,
                             seed: int = seed) -> bool:
                last.update(row)
                if done % 20 == 0 or row.get("walks", "") != "":
                    print(f"  task {task} seed {seed}: it {row['iteration']} {time.perf_counter() - t0:6.0f} s "
                          f"{row['samples']:>9} samples, ep {row['episode_length_s']:.1f} s, Performance "
                          f"{row['performance']:.3f}" + (
                              f", eval vx {row['eval_vx']:+.2f} {row['eval_step_hz']:.1f} Hz "
                              f"{row['eval_clearance_m'] * 1000:.0f} mm falls {row['eval_falls']}"
                              if row.get("walks", "") != "" else ""), flush=True)
                return stop["asked"]

            print(f"task {task}: ref vx {ref_vx:+.2f} -> target {target}, {args.preset} preset"
                  f"{' with fine tracking' if args.fine_tracking else ''}, {args.weights}, "
                  f"seed {seed}, budget {budget_min:g} min", flush=True)
            if stop["asked"]:
                break
            train(robot, ref, cfg, run, reference_path=ref_path, on_iteration=on_iteration, minutes=budget_min,
                  until_walks=not args.no_stop)
            wall = time.perf_counter() - t0
            walked = run / "walking.json"
            record = json.loads(walked.read_text()) if walked.exists() else {}
            ttw, held = record.get("time_to_walk"), record.get("stable_walk")
            rep = evaluate(robot, ref, run, VERDICT_SECONDS)
            row = {"robot": robot.spec.name, "task": task, "seed": seed, "preset": args.preset,
                   "fine_tracking": args.fine_tracking, "rewards_file": args.rewards and str(args.rewards),
                   "ppo_overrides": args.ppo, "env_overrides": args.env,
                   "budget_min": budget_min,
                   "time_to_walk_s": ttw and round(ttw["wall_s"], 1), "samples_to_walk": ttw and ttw["samples"],
                   "time_to_stable_walk_s": held and round(held["wall_s"], 1),
                   "samples_to_stable_walk": held and held["samples"],
                   "last_evaluation": record.get("last_evaluation"),
                   "wall_s": round(wall, 1), "samples": last.get("samples"),
                   "samples_per_s": round(last.get("samples", 0) / max(wall, 1e-9)), "eval_20s": rep.to_dict()}
            row["run"] = run.name
            (run / "bench.json").write_text(json.dumps(row, indent=2))
            _record(out / "results.json", row)
            a = rep.achieved
            verdict = (f"walks at {ttw['wall_s']:.0f} s ({ttw['samples'] / 1e6:.2f} M samples)" if ttw
                       else f"did not walk before SIGTERM ({wall:.0f} s)" if stop["asked"]
                       else f"did not walk in {budget_min:g} min")
            verdict += (f", stably at {held['wall_s']:.0f} s ({held['samples'] / 1e6:.2f} M samples)" if held
                        else ", not stably" if ttw else "")
            print(f"RESULT task {task} seed {seed}: {verdict}; 20 s eval: {'WALKS' if rep.walks else 'no'} "
                  f"vx {a[0]:+.3f} vy {a[1]:+.3f} wz {a[2]:+.3f}, falls {rep.falls}/{rep.envs}, "
                  f"{rep.step_frequency_hz:.2f} steps/s (ref {rep.reference_step_frequency_hz:.2f}), clearance "
                  f"{rep.swing_clearance_m * 1000:.0f} mm, double support {rep.double_support_fraction * 100:.0f} %"
                  + ("" if rep.walks else f"; fails: {'; '.join(rep.failed_checks)}"), flush=True)


def _record(path: Path, row: dict) -> None:
    """Add ``row`` to the results file of the folder (earlier invocations' rows kept), written atomically."""
    try:
        rows = json.loads(path.read_text()) if path.exists() else []
    except ValueError:
        rows = []
    from gaitref.atomic import write_text_atomic

    rows = [r for r in rows if isinstance(r, dict) and r.get("run") != row["run"]] + [row]
    write_text_atomic(path, json.dumps(rows, indent=2))


if __name__ == "__main__":
    main()
