"""Robustness benchmark: pushes, friction, latency and observation noise for trained runs, side by side.

For each run folder: the largest push (impulse, N s) every one of 16 robots survives from the front
and from the side (pushed once, 2 s into walking, watched 3 s more), the range of floor friction it
walks on (the walking criterion), the largest action latency it walks with, the gait under
observation noise (legged_gym's noise scales times 0, 1, 2), and a sim-to-sim check of its ONNX
policy (``gaitref play``: 2.5 ms steps, 50 solver iterations). Prints a Markdown table.

    python bench/bench_robustness.py runs/rb/nominal runs/rb/robust --names "default,robust"
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

IMPULSES_NS = (0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0)
FRICTIONS = (0.1, 0.15, 0.2, 0.3, 0.4, 0.6, 0.8, 1.0, 1.5, 2.0)
LATENCIES_S = (0.0, 0.005, 0.01, 0.015, 0.02, 0.03, 0.04, 0.06)
NOISE_MULTIPLIERS = (0.0, 1.0, 2.0)


def _row(v: float, r) -> dict:  # noqa: ANN001
    return {"value": v, "falls": r.falls, "walks": r.walks, "vx": r.achieved[0], "vy": r.achieved[1],
            "wz": r.achieved[2], "vx_error": abs(r.achieved[0] - r.target[0]), "step_hz": r.step_frequency_hz,
            "clearance_mm": r.swing_clearance_m * 1000}


def measure(run: Path, envs: int, seconds: float) -> dict:
    from gaitref.deploy import player, policy_file, schedule
    from gaitref.robot import load_robot
    from rl.env.randomization import robust_randomization
    from rl.evaluation.robustness import (
        PolicyUnderTest,
        contiguous_range,
        friction_sweep,
        largest_push,
        latency_sweep,
        noise_sweep,
        stays_up,
        walks,
    )

    t0 = time.perf_counter()
    p = PolicyUnderTest.load(run)
    kw = {"envs": envs, "seconds": seconds}
    out: dict = {"run": str(run), "preset": p.cfg.preset, "target": list(p.cfg.env.target)}
    for d in ("front", "side"):
        out[f"push_{d}_ns"] = largest_push(p, d, IMPULSES_NS, envs=envs)
    fr = friction_sweep(p, FRICTIONS, **kw)
    out["friction"] = [_row(v, r) for v, r in fr]
    out["friction_up"], out["friction_walks"] = contiguous_range(fr, 1.0, stays_up), contiguous_range(fr, 1.0, walks)
    lat = latency_sweep(p, LATENCIES_S, **kw)
    out["latency"] = [_row(v, r) for v, r in lat]
    out["latency_up"], out["latency_walks"] = contiguous_range(lat, 0.0, stays_up), contiguous_range(lat, 0.0, walks)
    out["noise"] = [_row(m, r) for m, r in noise_sweep(p, robust_randomization().obs_noise, NOISE_MULTIPLIERS, **kw)]
    info = policy_file.read_policy_info(run / "policy.json")
    rep = player.play(load_robot(info.robot), run / "policy.onnx", info,
                      [schedule.Segment(10.0, tuple(float(v) for v in info.target))])
    out["sim_to_sim"] = {"fell_at_s": rep.fell_at_s, "walks": rep.walk.walks, "vx": rep.walk.achieved[0],
                         "step_hz": rep.walk.step_frequency_hz, "failed": rep.walk.failed_checks}
    out["wall_s"] = time.perf_counter() - t0
    return out


def table(results: list[dict], names: list[str]) -> str:
    def rng(v, unit: str = "", scale: float = 1.0) -> str:  # noqa: ANN001
        return "none" if v is None else f"{v[0] * scale:g} - {v[1] * scale:g}{unit}"

    def noise(r: dict, m: float) -> str:
        n = next(x for x in r["noise"] if x["value"] == m)
        return (f"vx {n['vx']:.3f} (err {n['vx_error']:.3f}), {n['falls']}/16 fall, {n['step_hz']:.1f} steps/s"
                + (", walks" if n["walks"] else ""))

    def s2s(r: dict) -> str:
        s = r["sim_to_sim"]
        if s["fell_at_s"] is not None:
            return f"falls at {s['fell_at_s']:.1f} s"
        return f"{'walks' if s['walks'] else 'up, does not walk'}: vx {s['vx']:.3f}, {s['step_hz']:.2f} steps/s"

    rows = [
        ("largest push survived, from the front", lambda r: f"{r['push_front_ns']:g} N s"),
        ("largest push survived, from the side", lambda r: f"{r['push_side_ns']:g} N s"),
        ("floor friction with no fall", lambda r: rng(r["friction_up"])),
        ("floor friction where it walks (criterion)", lambda r: rng(r["friction_walks"])),
        ("action latency with no fall", lambda r: rng(r["latency_up"], " ms", 1000)),
        ("action latency where it walks (criterion)", lambda r: rng(r["latency_walks"], " ms", 1000)),
        *((f"observation noise x{m:g}", lambda r, m=m: noise(r, m)) for m in NOISE_MULTIPLIERS),
        ("sim-to-sim (gaitref play, 10 s)", s2s),
    ]
    lines = ["| | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    lines += [f"| {label} | " + " | ".join(fn(r) for r in results) + " |" for label, fn in rows]
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--names", default=None, help="column names, comma separated (default: the run folders)")
    ap.add_argument("--envs", type=int, default=16)
    ap.add_argument("--seconds", type=float, default=6.0, help="length of each walking evaluation [s]")
    ap.add_argument("--json", type=Path, default=None, help="also write every figure to this file")
    args = ap.parse_args()
    names = args.names.split(",") if args.names else [str(r) for r in args.runs]
    results = []
    for run in args.runs:
        r = measure(run, args.envs, args.seconds)
        results.append(r)
        print(f"{run}: measured in {r['wall_s']:.0f} s", flush=True)
    print(table(results, names))
    if args.json:
        args.json.write_text(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
