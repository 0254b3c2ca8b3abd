"""MOS and every humanoid URDF of example-robot-data through `robot init` then `robot check`, no hand edits.

    python bench/robot_survey.py [--out docs/results/<day>-robots/survey.json] [--only NAME,...]
    python bench/robot_survey.py --table docs/results/<day>-robots/survey.json   # its markdown table again

Prints one line per URDF (init: spec or the refusal; check: READY / NOT READY with the first problem;
the reachable vx range; the standing test) and writes them all to --out (JSON). Each URDF runs in a
fresh process, so that one robot's failure or memory cannot touch the next."""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: The humanoids and other bipeds of example-robot-data 4.x-6.x (robots/<folder>/<path>).
HUMANOIDS = [
    "alex_description/urdf/alex_nub_hands.urdf",
    "alex_description/urdf/alex_psyonic_hands.urdf",
    "alex_description/urdf/alex_sake_hands.urdf",
    "alexander_description/urdf/alexander_v1.lowerBodyOnly.urdf",
    "bolt_description/robots/bolt.urdf",
    "g1_description/urdf/g1_29dof_rev_1_0.urdf",
    "g1_description/urdf/g1_29dof_with_hand_rev_1_0.urdf",
    "human_description/robots/human.urdf",
    "icub_description/robots/icub.urdf",
    "icub_description/robots/icub_reduced.urdf",
    "romeo_description/urdf/romeo.urdf",
    "romeo_description/urdf/romeo_laas_small.urdf",
    "romeo_description/urdf/romeo_small.urdf",
    "simple_humanoid_description/urdf/simple_humanoid.urdf",
    "simple_humanoid_description/urdf/simple_humanoid_classical.urdf",
    "talos_data/robots/talos_full_v2.urdf",
    "talos_data/robots/talos_full_v2_box.urdf",
    "talos_data/robots/talos_reduced.urdf",
    "talos_data/robots/talos_reduced_box.urdf",
    "talos_data/robots/talos_reduced_corrected.urdf",
]

_ONE = r'''
import json, sys, time
from pathlib import Path
from gaitref.errors import GaitrefError
from gaitref.onboarding.init import init_spec
from gaitref.onboarding.check import check_robot
urdf, spec = Path(sys.argv[1]), Path(sys.argv[2])
row = {"urdf": sys.argv[3]}
t = time.perf_counter()
try:
    text, notes = init_spec(urdf, spec_dir=spec.parent)
except GaitrefError as e:
    row.update(init="refused", init_error=" ".join(str(e).split()), init_s=time.perf_counter() - t)
    print(json.dumps(row)); sys.exit(0)
spec.write_text(text)
row.update(init="spec", init_notes=notes, init_s=time.perf_counter() - t, spec=text)
t = time.perf_counter()
rep = check_robot(spec)
row.update(check_s=time.perf_counter() - t, ready=rep.ready, verdict=rep.verdict, problems=rep.problems,
           ranges=rep.ranges, gait=rep.gait_defaults, mass_kg=rep.mass_kg, joints=rep.joints,
           standing_height_m=rep.standing_height_m,
           stands=None if rep.standing is None else rep.standing.stands,
           slip_mm=None if rep.standing is None else 1000 * rep.standing.foot_slip_m)
print(json.dumps(row))
'''


#: Walks (where trained), by criterion v2: the result and the command behind it (data in docs/results/).
TRAINED = {
    "mos (robots/mos/mos.urdf)": "stably on task 1.1, seeds 1 and 2 in 8.5 and 7.2 min; seed 3 not in 10 "
                                 "(docs/results/2026-12-17-criterion-v2/)",
    "g1_description/urdf/g1_29dof_rev_1_0.urdf": (
        "stably on task 1.1, seeds 1-4 in 9.5-12.8 min (3.44-4.42 M samples), the pelvis 2.5 cm lower, with "
        "`bash examples/g1_walk.sh` (docs/results/2026-12-20-hops/); default preset: no stable walk in 15 min, "
        "seeds 1-3 (`bench/bench_learning.py --robot g1 --tasks 1.1 --seeds 1,2,3 --minutes 15`)"),
    "alexander_description/urdf/alexander_v1.lowerBodyOnly.urdf": (
        "seed 1 stably at vx 0.3 in 20.2 min (8.36 M samples) with `--rewards examples/stance_and_speed.toml "
        "--symmetry`, seed 2 not in 22 min (hops); "
        "seed 1 in play's physics fails hops (1.0/s) (`docs/results/2026-12-18-stance-anchor/alexander_stance.sh`); "
        "default preset: no in 30 min, feet slide 10.6 cm/s"),
}


def _did(row: dict) -> str:
    """What init had to decide beyond the first version's spec, from its notes."""
    out = []
    for n in row.get("init_notes", []):
        if n.startswith("[gait]: the geometric default with"):
            out.append("gait searched: " + n.split("with", 1)[1].split("(shape")[0].strip())
        elif "contact box" in n:
            out.append("contact box" + (" (visual bounds)" if "visual" in n and "no visual" not in n else ""))
        elif "up axis is not z" in n:
            out.append("turned z up")
        elif "MuJoCo rejects" in n:
            out.append("rejected mesh repaired")
    return "; ".join(dict.fromkeys(out)) or "-"


def markdown(rows: list[dict]) -> str:
    """The survey as a markdown table (one row per URDF)."""
    lines = ["| URDF | `robot init` | `robot check` | stands | reachable vx [m/s] | what init decided | walks |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["init"] != "spec":
            why = r["init_error"].split(": ", 1)[-1]
            lines.append(f"| {r['urdf']} | refused: {why} | - | - | - | - | - |")
            continue
        vx = r["ranges"].get("vx", [float("nan")] * 2)
        reach = "none" if vx[0] != vx[0] else f"{vx[0]:+.2f} .. {vx[1]:+.2f}"
        check = "READY" if r["ready"] else "NOT READY: " + "; ".join(p.split("; ", 1)[-1] for p in r["problems"])
        lines.append(f"| {r['urdf']} | spec | {check} | {'yes' if r['stands'] else 'no'} | {reach} | {_did(r)} | "
                     f"{TRAINED.get(r['urdf'], 'not trained')} |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=None, help="JSON file for the rows")
    ap.add_argument("--only", default="", help="comma-separated substrings of the URDF paths to run")
    ap.add_argument("--table", type=Path, default=None, help="print the markdown table of this survey JSON and stop")
    args = ap.parse_args()
    if args.table is not None:
        print(markdown(json.loads(args.table.read_text())))
        return
    from gaitref.robot import ROBOTS_DIR, example_robot_data_dir

    erd = example_robot_data_dir()
    rows = []
    names = [u for u in ["mos (robots/mos/mos.urdf)", *HUMANOIDS]
             if not args.only or any(s in u for s in args.only.split(","))]
    with tempfile.TemporaryDirectory() as tmp:
        for i, rel in enumerate(names):
            spec = Path(tmp) / f"robot{i}.toml"
            t = time.perf_counter()
            urdf = ROBOTS_DIR / "mos" / "mos.urdf" if rel.startswith("mos ") else erd / rel
            p = subprocess.run([sys.executable, "-c", _ONE, str(urdf), str(spec), rel],
                               capture_output=True, text=True)
            try:
                row = json.loads(p.stdout.strip().splitlines()[-1])
            except (IndexError, json.JSONDecodeError):
                row = {"urdf": rel, "init": "crashed", "init_error": (p.stderr.strip().splitlines() or ["?"])[-1]}
            row["wall_s"] = time.perf_counter() - t
            rows.append(row)
            if row["init"] != "spec":
                line = f"init {row['init']}: {row['init_error'][:160]}"
            else:
                vx = row["ranges"].get("vx", [float("nan")] * 2)
                first = row["problems"][0][:140] if row["problems"] else ""
                line = (f"{'READY' if row['ready'] else 'NOT READY'}; vx [{vx[0]:+.2f}, {vx[1]:+.2f}]; "
                        f"stands {row['stands']}; {first}")
            print(f"{rel:62s} {row['wall_s']:5.0f} s  {line}", flush=True)
    ready = sum(bool(r.get("ready")) for r in rows)
    print(f"{ready} of {len(rows)} READY")
    print(markdown(rows))
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(rows, indent=1) + "\n")
        print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
