"""Benchmark of reference authoring (issue 2): IK cost per frame, `gaitref make` wall time, and placo.

Prints, for a 10 s reference at 50 Hz (500 frames, vx = 0.4 m/s) on each robot:
- gaitref IK per frame [ms] (in process, median of 5);
- gaitref generation alone [s]: keyframes + splines + IK of all frames (in process, median of 5);
- `gaitref make` as a whole process [s] (interpreter start included, median of 5);
- placo's walk pattern generator + whole-body IK for the same walk: generation alone and whole
  process (median of 3), see bench/placo_peer.py;
and the ratios placo / gaitref. Targets: IK <= 0.1 ms/frame, make <= 0.5 s, >= 3x faster than
placo as a process and no slower on generation alone.

    python bench/bench_make.py [--robots mos,g1]
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
DURATION, VX = 10.0, 0.4


def gaitref_in_process(robot_name: str, repeats: int = 5) -> tuple[float, float, int]:
    from gaitref.authoring.gait import GaitParams
    from gaitref.authoring.ik import solve_path
    from gaitref.authoring.keyframes import interpolate, plan_keyframes
    from gaitref.authoring.reference import make_reference
    from gaitref.robot import load_robot

    r = load_robot(robot_name)
    p = GaitParams.for_robot(r.spec.gait_defaults, vx=VX)
    p = p.with_(cycles=math.ceil(DURATION / p.cycle_period - 1e-9))
    path = interpolate(p, plan_keyframes(p))
    ik, gen = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        solve_path(r, path)
        ik.append((time.perf_counter() - t0) / len(path.time))
        t0 = time.perf_counter()
        make_reference(r, p)
        gen.append(time.perf_counter() - t0)
    return statistics.median(ik), statistics.median(gen), len(path.time)


def wall(cmd: list[str], repeats: int) -> tuple[float, str]:
    times, out = [], ""
    for _ in range(repeats):
        t0 = time.perf_counter()
        res = subprocess.run(cmd, capture_output=True, text=True)
        times.append(time.perf_counter() - t0)
        if res.returncode != 0:
            raise SystemExit(f"command failed: {' '.join(cmd)}\n{res.stderr}")
        out = res.stdout
    return statistics.median(times), out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--robots", default="mos,g1")
    args = ap.parse_args()
    gaitref_bin = str(Path(sys.executable).with_name("gaitref"))
    rows = []
    for name in args.robots.split(","):
        from gaitref.authoring.gait import GaitParams
        from gaitref.robot import load_robot_spec

        g = GaitParams.for_robot(load_robot_spec(name).gait_defaults)
        cycles = math.ceil(DURATION / g.cycle_period - 1e-9)
        ik, gen, frames = gaitref_in_process(name)
        with tempfile.TemporaryDirectory() as tmp:
            make_s, _ = wall([gaitref_bin, "make", "--robot", name, "--vx", str(VX), "--cycles", str(cycles),
                              "--out", f"{tmp}/ref.npz"], 5)
        placo_s, out = wall([sys.executable, str(HERE / "placo_peer.py"), name, str(VX), str(DURATION)], 3)
        placo_gen = json.loads(out.strip().splitlines()[-1])["generation_s"]
        rows.append((name, frames, ik, gen, make_s, placo_gen, placo_s))
    print(f"10 s of walk at 50 Hz, vx = {VX} m/s, on {sys.platform}, python {sys.version.split()[0]}")
    print(f"{'robot':6} {'frames':>6} {'IK ms/frame':>11} {'gen s':>7} {'make s':>7} "
          f"{'placo gen s':>11} {'placo proc s':>12} {'x proc':>7} {'x gen':>7}")
    for name, frames, ik, gen, make_s, pg, ps in rows:
        print(f"{name:6} {frames:6d} {ik * 1e3:11.3f} {gen:7.3f} {make_s:7.3f} {pg:11.3f} {ps:12.3f} "
              f"{ps / make_s:7.2f} {pg / gen:7.2f}")
    print("targets: IK <= 0.100 ms/frame, make <= 0.5 s, x proc >= 3, x gen >= 1")


if __name__ == "__main__":
    main()
