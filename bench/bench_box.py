"""Command-box learning benchmark (issue 12): tracking of a command-box run over training, from its checkpoints.

Trains nothing itself: give it a run folder made by (alone on the machine, nothing beside it)

    gaitref make --grid "vx=-0.4:0.6:0.1,vy=-0.2:0.2:0.05,wz=-1:1:0.25" --out lib.npz
    gaitref train lib.npz --commands "vx=-0.3:0.5,vy=-0.15:0.15,wz=-0.8:0.8" --target 0.3,0,0 --minutes 75 --out box

and it runs up to ``--points`` of the run's checkpoints (spread over training) through the run's default
60 s command schedule (rl.evaluation.box.default_schedule: forward, turns, sideways, backward, stop), 16
robots, deterministically, and prints per checkpoint: iteration, samples, training wall time [min],
time-weighted mean |vx|, |vy|, |wz| errors, falls, step frequency and swing clearance, and whether it tracks
by the issue's criterion (rl.evaluation.box.TrackingCriterion: |vx err| <= 0.08 m/s, |wz err| <= 0.2
rad/s, no falls, the reference's rhythm). The last checkpoint (with ``--select [schedule|box|gains]``: the one
``gaitref train --select`` would export, chosen again; with ``--exported``: the one the run's ``selection.json``
names) is also evaluated over a 5 x 3 x 5 grid of the box (where in the box it fails). With ``--plot-dir`` it
writes the tracking curve, that checkpoint's schedule figure and its map.
``--commands`` puts the schedule and the map on another box than the run's (a run trained on a wider box, judged
on the issue's).

    python bench/bench_box.py box --plot-dir docs --json box.json
    python bench/bench_box.py wider --commands "vx=-0.3:0.5,vy=-0.15:0.15,wz=-0.8:0.8" --json wider.json
    python bench/bench_box.py --redraw box.json --plot-dir docs   # the gains and figures again, from the JSON
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from policy_args import add_box_option, box_option, exported_selection


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run", type=Path, nargs="?", help="a command-box run folder (gaitref train LIB --commands ...)")
    ap.add_argument("--points", type=int, default=8,
                    help="checkpoints to evaluate, spread over training (1: the newest)")
    ap.add_argument("--plot-dir", type=Path, default=None, help="write box_tracking_curve.png, box_schedule.png, "
                    "box_map.png here")
    ap.add_argument("--with-noise", action="store_true", help="sample each policy with its exploration noise (as "
                    "training collects), not its mean (as deployed): what training rewards")
    ap.add_argument("--json", type=Path, default=None, help="write the figures to this JSON file")
    add_box_option(ap)
    ap.add_argument("--select", nargs="?", const="schedule", default=None, choices=("schedule", "box", "gains"),
                    help="map the checkpoint that gaitref train --select schedule (the default here), box or gains "
                    "chooses (rl/evaluation/selection.py) instead of the newest, and print every candidate's score")
    ap.add_argument("--exported", action="store_true",
                    help="map the checkpoint the run exported (its selection.json, written by gaitref train --select) "
                    "without choosing again")
    ap.add_argument("--redraw", type=Path, default=None, metavar="JSON",
                    help="evaluate nothing: print the gains and redraw the figures from a --json file of this script")
    args = ap.parse_args()
    if args.redraw is not None:
        return _redraw(args.redraw, args.plot_dir)
    if args.run is None:
        ap.error("give a run folder, or --redraw JSON")
    if args.points < 1:
        ap.error(f"--points must be at least 1 (got {args.points})")
    if args.exported and args.select is not None:
        ap.error("give --exported or --select, not both")

    import numpy as np
    import torch

    from gaitref.atomic import write_json_atomic
    from gaitref.authoring.library import load_with_robot
    from rl.evaluation.box import TrackingCriterion, map_gains, plot_map, plot_schedule
    from rl.evaluation.policy import evaluate_box
    from rl.runs.curves import read_progress
    from rl.runs.folder import checkpoints

    run = args.run
    lib, robot = load_with_robot(run / "library.npz")
    box = box_option(ap, args.commands, lib)
    progress = read_progress(run)
    row_of = {int(it): i for i, it in enumerate(progress["iteration"])}
    found = sorted(checkpoints(run))
    # spread from the oldest to the newest; one point is the newest (the last one is the one mapped)
    pick = sorted({round(i) for i in np.linspace(0 if args.points > 1 else len(found) - 1, len(found) - 1,
                                                  min(args.points, len(found)))})
    map_at, selection, chosen = len(found) - 1, None, None
    if args.select is not None:
        from rl.config import TrainConfig
        from rl.evaluation.selection import select_checkpoint
        from rl.runs.folder import load_run_config

        average = TrainConfig.from_dict(load_run_config(run)["train"]).select_average  # the run's --select-average
        averages = f", with averages of {average}" if average > 1 else ""
        print(f"command-box run {run}: choosing the checkpoint to map as gaitref train --select {args.select} does "
              f"(rl.evaluation.selection, on the run's own box{averages})")
        selection = select_checkpoint(robot, lib, run, mode=args.select, average=average,
                                      on_candidate=lambda c: print(f"  {c.line()}", flush=True))
        chosen = (selection.iteration, selection.path)
        print(f"  chosen: {selection.path.name}")
    elif args.exported:
        chosen = exported_selection(run)
        print(f"command-box run {run}: mapping the exported {chosen[1].name} (selection.json)")
    if chosen is not None:
        if not any(p.name == chosen[1].name for _, p in found):  # an average (--select-average): mapped last
            found.append(chosen)
        map_at = next(i for i, (_, p) in enumerate(found) if p.name == chosen[1].name)
        pick = sorted(set(pick) | {map_at})
    crit = TrackingCriterion()
    noise = ", with the training noise" if args.with_noise else ""
    on = f" of the box {args.commands}" if box is not None else ""
    print(f"command-box run {run}: {len(found)} checkpoints, evaluating {len(pick)} over the 60 s default schedule{on} "
          f"(16 robots{noise}); tracks = |vx err| <= {crit.vx_error} m/s, |wz err| <= {crit.wz_error} rad/s, no falls, "
          "the reference's rhythm")
    print(f"{'iter':>6} {'samples':>10} {'min':>6} {'|vx err|':>9} {'|vy err|':>9} {'|wz err|':>9} {'falls':>6} "
          f"{'steps/s':>8} {'clear mm':>9}  tracks")
    results = []
    sched = mapped_sched = grid = gains = None
    for i in pick:
        it, path = found[i]
        mapped = i == map_at
        torch.manual_seed(0)
        sched, g = evaluate_box(robot, lib, run, envs=16, checkpoint=path, map_counts=(5, 3, 5) if mapped else None,
                                with_noise=args.with_noise, box=box)
        grid, mapped_sched = (g, sched) if mapped else (grid, mapped_sched)
        i_row = row_of[it]
        e = sched.mean_abs_error
        res = {"iteration": it, "samples": int(progress["samples"][i_row]),
               "wall_min": progress["wall_s"][i_row] / 60, "mean_abs_error": e, "falls": sched.falls,
               "step_frequency_hz": sched.step_frequency_hz, "swing_clearance_m": sched.swing_clearance_m,
               "tracks": sched.tracks, "failed_checks": sched.failed_checks}
        results.append(res)
        print(f"{it:6d} {res['samples']:10d} {res['wall_min']:6.1f} {e[0]:9.3f} {e[1]:9.3f} {e[2]:9.3f} "
              f"{sched.falls:6d} {sched.step_frequency_hz:8.2f} {sched.swing_clearance_m * 1000:9.0f}  "
              f"{'yes' if sched.tracks else 'no: ' + '; '.join(sched.failed_checks)}")
    sched = mapped_sched
    assert sched is not None
    print(f"checkpoint {found[map_at][0]}, per segment (reference step frequency "
          f"{sched.reference_step_frequency_hz:.2f} Hz):")
    for s in sched.segments:
        c, a, er = s.command, s.achieved, s.abs_error
        print(f"  {s.start_s:5.1f} s  command ({c[0]:+.2f}, {c[1]:+.2f}, {c[2]:+.2f})  achieved "
              f"({a[0]:+.2f}, {a[1]:+.2f}, {a[2]:+.2f})  |err| vx {er[0]:.3f} wz {er[2]:.3f}")
    if grid is not None:
        err, cmds, falls = np.array(grid.abs_error), np.array(grid.commands), np.array(grid.falls)
        gains = map_gains(grid, lib.reachable_box(), criterion=crit)
        print(f"box map (5 x 3 x 5 commands, {grid.robots_per_point} robots each, {grid.seconds:g} s): "
              f"{int((falls > 0).sum())} commands with falls")
        print(f"  {_gains_line(gains, lib.reachable_box())}")
        for name, col in (("vx", 0), ("wz", 2)):
            worst = np.argsort(-np.nan_to_num(err[:, col], nan=9.0))[:5]
            print(f"  worst |{name} err|: " + ", ".join(
                f"({cmds[j, 0]:+.2f}, {cmds[j, 1]:+.2f}, {cmds[j, 2]:+.2f}) {err[j, col]:.2f}" for j in worst))
    if args.plot_dir is not None:
        out = args.plot_dir
        out.mkdir(parents=True, exist_ok=True)
        print(f"wrote {_plot_curve(results, out / 'box_tracking_curve.png', crit)}")
        print(f"wrote {plot_schedule(sched, out / 'box_schedule.png')}")
        if grid is not None:
            print(f"wrote {plot_map(grid, out / 'box_map.png')}")
    if args.json is not None:
        write_json_atomic(args.json, {"with_noise": args.with_noise, "curve": results,
                                      "map": grid.to_dict() if grid else None,
                                      "gains": gains.to_dict() if grid else None, "schedule": sched.to_dict(),
                                      "reachable_box": lib.reachable_box(), "box": args.commands,
                                      "mapped_iteration": found[map_at][0],
                                      "selection": selection.to_dict() if selection is not None else None})


def _redraw(path: Path, plot_dir: Path | None) -> None:
    """The gains of a --json file's map (from its reachable box) and, with ``plot_dir``, its three figures."""

    from gaitref.deploy.player import SegmentReport
    from rl.evaluation.box import MapReport, ScheduleReport, TrackingCriterion, map_gains, plot_map, plot_schedule

    d = json.loads(path.read_text())
    for r in d["curve"]:  # a checkpoint whose robots all fell has no errors: written as null
        r["mean_abs_error"] = [float("nan") if v is None else v for v in r["mean_abs_error"]]
    grid = MapReport(**d["map"])
    box = {k: tuple(v) for k, v in d["reachable_box"].items()}
    print(f"{path}: {_gains_line(map_gains(grid, box), box)}")
    if plot_dir is not None:
        sched = ScheduleReport(**{**d["schedule"], "segments": [SegmentReport(**s) for s in d["schedule"]["segments"]]})
        plot_dir.mkdir(parents=True, exist_ok=True)
        print(f"wrote {_plot_curve(d['curve'], plot_dir / 'box_tracking_curve.png', TrackingCriterion())}")
        print(f"wrote {plot_schedule(sched, plot_dir / 'box_schedule.png')}")
        print(f"wrote {plot_map(grid, plot_dir / 'box_map.png')}")


def _gains_line(g, reachable_box: dict) -> str:
    """One line of a map's :class:`rl.evaluation.box.MapGains` (the run's print and ``--redraw``'s)."""
    return (f"{g.within_bounds} of {g.points} commands within both bounds and without falls; gains over the "
            f"commands inside the library's reachable box {reachable_box} with |command| >= {g.min_command}: vx "
            f"{g.vx_gain:.2f} ({g.vx_points} commands), wz {g.wz_gain:.2f} ({g.wz_points}; left turns "
            f"{g.wz_gain_left:.2f}, right {g.wz_gain_right:.2f}); robots fallen at "
            f"commands inside that box: {g.falls_in_reachable_box}")


def _plot_curve(results: list[dict], out: Path, crit) -> Path:
    from gaitref.plotting import _pyplot, save_figure

    plt = _pyplot()
    s = [r["samples"] / 1e6 for r in results]
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    axes[0].plot(s, [r["mean_abs_error"][0] for r in results], "o-", label="|vx error| [m/s]")
    axes[0].plot(s, [r["mean_abs_error"][2] for r in results], "s-", label="|wz error| [rad/s]")
    axes[0].axhline(crit.vx_error, color="C0", ls=":", lw=1)
    axes[0].axhline(crit.wz_error, color="C1", ls=":", lw=1)
    axes[0].set_ylabel("mean |error| over the schedule")
    axes[0].legend(fontsize=8)
    axes[1].plot(s, [r["falls"] for r in results], "o-", color="C3")
    axes[1].set_ylabel("robots fallen (of 16) in 60 s")
    for ax in axes:
        ax.set_xlabel("samples [M]")
        ax.grid(alpha=0.3)
    fig.suptitle("command-box policy over training: the 60 s schedule (dotted: the issue's bounds)")
    fig.tight_layout()
    return save_figure(fig, out)


if __name__ == "__main__":
    main()
