"""Benchmark of gait libraries (issue 12): `gaitref make --grid` for the issue's grid, and the interpolation.

Prints, for MOS and the grid vx=-0.4:0.6:0.1, vy=-0.2:0.2:0.1, wz=-1:1:0.25 (11 x 5 x 9 = 495 points):
- the build in process on all cores and on one (median of 3) [s];
- `gaitref make --grid` as a whole process, interpreter start included (median of 3) [s];
- the peer's way for comparison: one `make_reference` of 3 cycles per grid point, serially [s];
- reachable points and the reachable box;
- `GaitLibrary.blend` of 1024 commands (a training reset of every environment) [ms].
Target: the library builds in under 10 s here.

    python bench/bench_library.py
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

GRID = "vx=-0.4:0.6:0.1,vy=-0.2:0.2:0.1,wz=-1:1:0.25"


def main() -> None:
    import numpy as np

    from gaitref.authoring import library, reference
    from gaitref.authoring.gait import GaitParams
    from gaitref.errors import GaitrefError
    from gaitref.robot import load_robot

    robot = load_robot("mos")
    axes = library.parse_grid(GRID)
    n = int(np.prod([len(v) for v in axes.values()]))
    cores = os.cpu_count() or 1
    t_all, t_one = [], []
    for _ in range(3):
        t0 = time.perf_counter()
        lib = library.build_library(robot, axes)
        t_all.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        library.build_library(robot, axes, workers=1)
        t_one.append(time.perf_counter() - t0)
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "lib.npz"
        t_proc = []
        for _ in range(3):
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-m", "gaitref_cli.main", "make", "--grid", GRID, "--out", str(out)],
                           check=True, capture_output=True)
            t_proc.append(time.perf_counter() - t0)
        size = out.stat().st_size
    t0 = time.perf_counter()
    for cmd in np.array(np.meshgrid(*axes.values(), indexing="ij")).reshape(3, -1).T:
        try:
            reference.make_reference(robot, GaitParams.for_robot(robot.spec.gait_defaults, vx=cmd[0], vy=cmd[1],
                                                                 wz=cmd[2], cycles=3))
        except GaitrefError:
            pass
    t_peer = time.perf_counter() - t0
    rng = np.random.default_rng(0)
    box = lib.reachable_box()
    lo, hi = np.array([box[a][0] for a in library.AXES]), np.array([box[a][1] for a in library.AXES])
    cmds = lo + (hi - lo) * rng.random((1024, 3))
    t0 = time.perf_counter()
    for _ in range(10):
        lib.blend(cmds)
    t_blend = (time.perf_counter() - t0) / 10
    print(f"gait library, MOS, grid {GRID}: {n} points, {int(lib.reachable.sum())} reachable; "
          f"reachable box {library.format_box(box)}; file {size / 1e6:.1f} MB")
    print(f"  build in process, {cores} processes: {statistics.median(t_all):.2f} s (median of 3)")
    print(f"  build in process, 1 process:        {statistics.median(t_one):.2f} s")
    print(f"  gaitref make --grid (whole process): {statistics.median(t_proc):.2f} s   target < 10 s")
    print(f"  one make_reference (3 cycles) per point, serially: {t_peer:.2f} s")
    print(f"  blend of 1024 commands: {t_blend * 1000:.1f} ms")


if __name__ == "__main__":
    main()
