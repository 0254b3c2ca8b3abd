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


def measure(run: Path, envs: int, seconds: float) -> dict:
    from gaitref import player
    from gaitref.robot import load_robot
    from rl.randomization import robust_randomization
    from rl.robustness import PolicyUnderTest, friction_range, largest_latency, largest_push, noise_tracking

    t0 = time.perf_counter()
    p = PolicyUnderTest.load(run)
    kw = {"envs": envs, "seconds": seconds}
    out: dict = {"run": str(run), "preset": p.cfg.preset, "target": list(p.cfg.env.target)}
    for d in ("front", "side"):
        out[f"push_{d}_ns"] = largest_push(p, d, IMPULSES_NS, envs=envs)
    fr, rng = friction_range(p, FRICTIONS, **kw)
    out["friction"], out["friction_range"] = fr, rng
    lat, best = largest_latency(p, LATENCIES_S, **kw)
    out["latency"], out["latency_max_s"] = lat, best
    noise = robust_randomization().obs_noise
    out["noise"] = [{"multiplier": m, "vx_error": abs(r.achieved[0] - r.target[0]), "falls": r.falls,
                     "walks": r.walks, "step_hz": r.step_frequency_hz}
                    for m, r in noise_tracking(p, noise, NOISE_MULTIPLIERS, **kw)]
    info = player.read_policy_info(run / "policy.json")
    rep = player.play(load_robot(info.robot), run / "policy.onnx", info,
                      [player.Segment(10.0, tuple(float(v) for v in info.target))])
    out["sim_to_sim"] = {"fell_at_s": rep.fell_at_s, "walks": rep.walk.walks, "vx": rep.walk.achieved[0],
                         "step_hz": rep.walk.step_frequency_hz, "failed": rep.walk.failed_checks}
    out["wall_s"] = time.perf_counter() - t0
    return out


def table(results: list[dict], names: list[str]) -> str:
    def cell(r: dict, key: str) -> str:
        if key == "push_front_ns" or key == "push_side_ns":
            return f"{r[key]:g} N s"
        if key == "friction_range":
            v = r[key]
            return "does not walk at 1.0" if v is None else f"{v[0]:g} - {v[1]:g}"
        if key == "latency_max_s":
            v = r[key]
            return "none" if v is None else f"{v * 1000:g} ms"
        if key.startswith("noise"):
            m = float(key.split("_")[1])
            n = next(x for x in r["noise"] if x["multiplier"] == m)
            return (f"|vx err| {n['vx_error']:.3f} m/s, {n['falls']}/16 fall"
                    + (", walks" if n["walks"] else ""))
        if key == "sim_to_sim":
            s = r[key]
            if s["fell_at_s"] is not None:
                return f"falls at {s['fell_at_s']:.1f} s"
            return f"{'walks' if s['walks'] else 'up, does not walk'}: vx {s['vx']:.3f}, {s['step_hz']:.2f} steps/s"
        return str(r[key])

    rows = [("largest push survived, from the front", "push_front_ns"),
            ("largest push survived, from the side", "push_side_ns"),
            ("floor friction walked on", "friction_range"), ("largest latency walked with", "latency_max_s"),
            ("observation noise x0", "noise_0"), ("observation noise x1 (training's)", "noise_1"),
            ("observation noise x2", "noise_2"), ("sim-to-sim (gaitref play, 10 s)", "sim_to_sim")]
    lines = ["| | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    lines += [f"| {label} | " + " | ".join(cell(r, key) for r in results) + " |" for label, key in rows]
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
