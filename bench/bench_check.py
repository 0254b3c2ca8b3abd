"""Benchmark of `gaitref check` (issue 3): simulation speed of a 10 s open-loop check.

For each of the paper's MOS references (10 s long, vx = -0.4, 0.15, 0.4 m/s) and a G1 one:
- simulation wall time of the whole check (reference run, which stops 0.5 s after a fall, plus
  the 10 s control run), in process, median of 5, and the real-time factor of the 10 s control run;
- the whole `gaitref check REF` command as a process (interpreter start included), median of 3.
Target: a 10 s check >= 100x real time, i.e. <= 0.1 s of simulation wall time.

    python bench/bench_check.py
"""

from __future__ import annotations

import math
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def main() -> None:
    from gaitref.authoring import reference
    from gaitref.authoring.gait import GaitParams
    from gaitref.robot import load_robot
    from gaitref.simulation.playback import check

    gaitref_bin = str(Path(sys.executable).with_name("gaitref"))
    cases = [("mos", -0.4), ("mos", 0.15), ("mos", 0.4), ("g1", 0.4)]
    print(f"{'robot':6} {'vx':>6} {'verdict':44} {'sim wall s':>10} {'control x RT':>12} {'command s':>10}")
    with tempfile.TemporaryDirectory() as tmp:
        for name, vx in cases:
            r = load_robot(name)
            g = GaitParams.for_robot(r.spec.gait_defaults, vx=vx)
            ref = reference.make_reference(r, g.with_(cycles=math.ceil(10.0 / g.cycle_period - 1e-9)))
            path = reference.save(ref, Path(tmp) / f"{name}_{vx}.npz")
            walls, rts = [], []
            for _ in range(5):
                rep, _, _ = check(r, ref, 10.0)
                walls.append(rep.reference_run.sim_wall_s + rep.control_run.sim_wall_s)
                rts.append(rep.control_run.simulated_s / rep.control_run.sim_wall_s)
            cmd = []
            for _ in range(3):
                t0 = time.perf_counter()
                subprocess.run([gaitref_bin, "check", str(path), "--duration", "10"], check=True, capture_output=True)
                cmd.append(time.perf_counter() - t0)
            print(f"{name:6} {vx:6.2f} {rep.reference_run.verdict[:44]:44} {statistics.median(walls):10.3f} "
                  f"{statistics.median(rts):12.0f} {statistics.median(cmd):10.3f}")
    print("target: sim wall <= 0.100 s per 10 s check (>= 100x real time)")


if __name__ == "__main__":
    main()
