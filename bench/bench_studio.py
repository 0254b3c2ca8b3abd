"""Benchmark of the studio (issue 28): how live it feels on a robot.

Prints, on MOS (or --robot):
- the re-make latency [ms]: one field changed, the reference re-made as the page does it
  (:meth:`gaitref.studio.session.AuthorSession.remake`: keyframes, splines, IK of every frame of make's
  default 10 cycles, the limit flags), over 40 changes of vx, wz, swing height and step period: median, p90, max;
- the page's round trip [ms]: the same change made through a field of the served page (the handler on a real
  viser server, without a browser), median;
- the background reachable-range search of the three command components [s];
- a check (open loop and held posture, the reference's full duration) [s];
- `gaitref studio` start [s]: the process started until it prints its address (median of 3).

    python bench/bench_studio.py [--robot mos] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import socket
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def changes(n: int = 40) -> list[dict[str, float]]:
    rng = np.random.default_rng(0)
    out = []
    for k in range(n):
        field = ("vx", "wz", "swing_height", "step_period")[k % 4]
        value = {"vx": rng.uniform(-0.3, 0.5), "wz": rng.uniform(-0.6, 0.6), "swing_height": rng.uniform(0.02, 0.06),
                 "step_period": rng.choice([0.26, 0.3, 0.34])}[field]
        out.append({field: round(float(value), 3)})
    return out


def start_seconds(robot: str, repeats: int = 3) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        p = subprocess.Popen([sys.executable, "-m", "gaitref_cli.main", "studio", "--robot", robot, "--port",
                              str(_free_port())], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                             cwd=REPO)
        for line in p.stdout:
            if line.startswith("gaitref studio (") and "http://" in line:
                times.append(time.perf_counter() - t0)
                break
        p.terminate()
        p.wait(10)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--robot", default="mos")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()

    import viser

    from gaitref.robot import load_robot
    from gaitref.studio.app import Studio
    from gaitref.studio.session import AuthorSession

    r = load_robot(args.robot)
    s = AuthorSession(r, args.robot)
    lat = []
    for c in changes():
        a = s.remake(**c)
        lat.append(a.remake_s * 1000)
    ok = sum(1 for c in changes() if s.remake(**c).ok)
    t0 = time.perf_counter()
    s.remake(vx=0.4)
    s.reachable()
    reach_s = time.perf_counter() - t0 - s.authored.remake_s
    t0 = time.perf_counter()
    s.check()
    check_s = time.perf_counter() - t0

    server = viser.ViserServer(host="127.0.0.1", port=_free_port(), verbose=False)
    app = Studio(server, AuthorSession(r, args.robot))
    page = []
    for c in changes():
        (field, value), = c.items()
        app.fields[field].value = value
        t0 = time.perf_counter()
        app.on_change()
        page.append((time.perf_counter() - t0) * 1000)
    app.stop()
    server.stop()
    start = start_seconds(args.robot)

    figures = {
        "robot": args.robot, "frames": s.authored.reference.n_frames if s.authored.reference is not None else None,
        "remake_ms_median": statistics.median(lat), "remake_ms_p90": float(np.percentile(lat, 90)),
        "remake_ms_max": max(lat), "changes": len(lat), "changes_reachable": ok,
        "page_round_trip_ms_median": statistics.median(page), "reachable_ranges_s": reach_s, "check_s": check_s,
        "studio_start_s": start,
    }
    print(f"studio on {args.robot}: re-make after one change (10 cycles, {figures['frames']} frames): median "
          f"{figures['remake_ms_median']:.0f} ms, p90 {figures['remake_ms_p90']:.0f} ms, max "
          f"{figures['remake_ms_max']:.0f} ms over {len(lat)} changes ({ok} reachable)")
    print(f"  through the page's handler (re-make, paths redrawn, search restarted): median "
          f"{figures['page_round_trip_ms_median']:.0f} ms")
    print(f"  reachable ranges of vx, vy, wz (in the background): {reach_s:.2f} s; check: {check_s:.2f} s")
    print(f"  gaitref studio start until it prints its address: {start:.2f} s (median of 3)")
    if args.json:
        args.json.write_text(json.dumps(figures, indent=2) + "\n")


if __name__ == "__main__":
    main()
