"""Where a stance foot's sliding comes from: a trained run's policy, deterministically, split by cause.

Criterion v2's sliding figure is the mean horizontal speed of the sole frame while the foot stays on the
floor. It has two possible sources, which call for different fixes, and a timing worth separating:

- **slip**: the foot's contact geometry itself moves on the floor (the slowest-moving of the foot's collision
  geoms that touch the floor still moves): friction or the contact model gives way;
- **pivot**: the foot turns about a point that does not slide (yaw about one contact, or pitch/roll while
  one edge is down): the sole frame moves, the contact does not;
- and, for either, the phase of the stance (first and last 40 ms of a stance against its middle), which
  shows touch-downs with a swing foot still moving and lift-offs that drag.

Prints one table; ``--json`` writes it. Run alone (it is a short simulation, a few seconds).

    python bench/stance_slip.py runs/s20/g1_task1.1_..._seed1 --robot g1 --ref runs/s20/g1_ref_vx+0.40.npz
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

#: A geom touches the floor when its lowest point is within this height of the floor [m].
TOUCH_M = 0.003
#: Samples this close to a touch-down or a lift-off [s] count as the stance's edge.
EDGE_S = 0.04


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run", type=Path, help="a training run folder")
    ap.add_argument("--robot", default="mos", help="built-in robot or a robot spec .toml")
    ap.add_argument("--ref", type=Path, required=True, help="the run's reference .npz")
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--json", type=Path, default=None)
    ap.add_argument("--solver", default=None, help="evaluate in another solver than the run's (newton, pgs, cg)")
    ap.add_argument("--iterations", type=int, default=None, help="... with this many solver iterations")
    ap.add_argument("--impratio", type=float, default=None, help="evaluate with this friction-to-normal "
                    "impedance ratio (MuJoCo's opt.impratio; 1 by default: soft friction)")
    ap.add_argument("--elliptic", action="store_true", help="evaluate with elliptic friction cones")
    args = ap.parse_args()

    import mujoco

    from gaitref.authoring import reference
    from gaitref.robot import load_robot
    from gaitref.rotations import yaw_of_quat_wxyz
    from rl.evaluation.policy import evaluate

    if args.solver or args.iterations:  # the environment takes its solver from the run's EnvConfig
        from dataclasses import replace

        import rl.evaluation.policy as policy_module

        class _Env(policy_module.MimicEnv):
            def __init__(self, robot, source, cfg, **kw):
                cfg = replace(cfg, solver=args.solver or cfg.solver,
                              solver_iterations=args.iterations or cfg.solver_iterations)
                super().__init__(robot, source, cfg, **kw)

        policy_module.MimicEnv = _Env
    if args.impratio or args.elliptic:
        import rl.env.mimic as mimic_module

        built = mimic_module.build_model

        def build(robot, physics=None):
            m = built(robot, physics)
            if args.impratio:
                m.opt.impratio = args.impratio
            if args.elliptic:
                m.opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
            return m

        mimic_module.build_model = build
    robot = load_robot(args.robot)
    ref = reference.load(args.ref, robot)
    rec: dict[str, list] = {"site": [], "geoms": [], "contact": [], "yaw": []}
    state: dict = {}

    def callback(env, k: int) -> None:
        if not state:
            m = env.model
            feet = [_foot_geoms(m, int(s)) for s in env.index.sole_site]
            state.update(dt=env.dt, feet=feet, geom_xpos=env.batch.bind("geom_xpos"), xquat=env.batch.bind("xquat"),
                         bodies=[int(m.site_bodyid[s]) for s in env.index.sole_site],
                         bottom=[[float(_bottom(m, g)) for g in f] for f in feet])
        s = env.last_quantities
        rec["site"].append(s.foot_xy.copy())
        rec["contact"].append(s.contact.copy())
        gx = state["geom_xpos"]
        rec["geoms"].append([gx[:, f, :].copy() for f in state["feet"]])
        q = state["xquat"][:, state["bodies"], :]  # (N, 2, 4) wxyz
        rec["yaw"].append(yaw_of_quat_wxyz(q))

    report = evaluate(robot, ref, args.run, args.seconds, frame_callback=callback)
    dt = state["dt"]  # the control period: one sample per control step
    site = np.array(rec["site"])  # (T, N, 2, 2)
    contact = np.array(rec["contact"])  # (T, N, 2)
    yaw = np.unwrap(np.array(rec["yaw"]), axis=0)
    held = contact[1:] & contact[:-1]
    v_site = np.linalg.norm(np.diff(site, axis=0), axis=-1) / dt  # (T-1, N, 2)
    v_contact = np.full_like(v_site, np.nan)
    touching = np.zeros(v_site.shape, dtype=int)  # how many of the foot's geoms touch at both ends of the step
    for foot in range(2):
        g = np.array([step[foot] for step in rec["geoms"]])  # (T, N, G, 3)
        low = g[..., 2] + np.array(state["bottom"][foot]) < TOUCH_M  # geoms touching at the sample
        both = low[1:] & low[:-1]
        v = np.linalg.norm(np.diff(g[..., :2], axis=0), axis=-1) / dt  # (T-1, N, G)
        touching[..., foot] = both.sum(axis=-1)
        v = np.where(both, v, np.inf).min(axis=-1)
        v_contact[..., foot] = np.where(np.isfinite(v), v, np.nan)
    yaw_rate = np.abs(np.diff(yaw, axis=0)) / dt
    # time since touch-down and until lift-off of every held sample
    t_len = contact.shape[0]
    since = np.zeros_like(contact, dtype=float)
    until = np.zeros_like(contact, dtype=float)
    for k in range(1, t_len):
        since[k] = np.where(contact[k], np.where(contact[k - 1], since[k - 1] + dt, 0.0), 0.0)
    until[-1] = np.where(contact[-1], 1e9, 0.0)
    for k in range(t_len - 2, -1, -1):
        until[k] = np.where(contact[k], np.where(contact[k + 1], until[k + 1] + dt, 0.0), 0.0)
    edge = (since[1:] < EDGE_S) | (until[:-1] < EDGE_S)
    ok = held & np.isfinite(v_contact)

    def mean(a: np.ndarray, m: np.ndarray) -> float:
        return float(a[m].mean()) if m.any() else float("nan")

    # per stance spell: the sole's net displacement against its path, over the spell's duration
    net, path = [], []
    for e in range(contact.shape[1]):
        for foot in range(2):
            c = contact[:, e, foot]
            k = 0
            while k < t_len:
                if not c[k]:
                    k += 1
                    continue
                j = k
                while j + 1 < t_len and c[j + 1]:
                    j += 1
                if j - k >= 5:  # spells of at least 0.1 s
                    xy = site[k : j + 1, e, foot]
                    dur = (j - k) * dt
                    net.append(float(np.linalg.norm(xy[-1] - xy[0]) / dur))
                    path.append(float(np.linalg.norm(np.diff(xy, axis=0), axis=-1).sum() / dur))
                k = j + 1
    out = {
        "run": str(args.run), "seconds": args.seconds, "solver": args.solver, "iterations": args.iterations,
        "impratio": args.impratio, "elliptic": args.elliptic, "criterion_sliding_mps": report.stance_slip_mps,
        "held_samples": int(held.sum()),
        "sole_speed_mps": mean(v_site, held),
        "contact_slip_mps": mean(v_contact, ok),
        "sole_speed_edges_mps": mean(v_site, held & edge), "sole_speed_middle_mps": mean(v_site, held & ~edge),
        "edge_share_of_samples": float((held & edge).sum() / max(1, held.sum())),
        "contact_slip_middle_mps": mean(v_contact, ok & ~edge),
        "foot_yaw_rate_radps": mean(yaw_rate, held),
        "stance_spells": len(net),
        "spell_net_speed_mps": float(np.mean(net)) if net else float("nan"),
        "spell_path_speed_mps": float(np.mean(path)) if path else float("nan"),
        "by_touching_geoms": {int(c): {"share": float((held & (touching == c)).sum() / max(1, held.sum())),
                                       "sole_speed_mps": mean(v_site, held & (touching == c)),
                                       "foot_yaw_rate_radps": mean(yaw_rate, held & (touching == c))}
                              for c in np.unique(touching[held])},
        "sole_speed_p50_p90_mps": [float(np.percentile(v_site[held], p)) for p in (50, 90)] if held.any() else [],
        "walks": report.walks, "failed_checks": report.failed_checks,
    }
    for k, v in out.items():
        print(f"{k:28s} {v}")
    if args.json:
        args.json.write_text(json.dumps(out, indent=2))


def _foot_geoms(model, site: int) -> list[int]:
    """The collision geoms of the body holding sole ``site``, or of its nearest ancestor that has any (MOS's sole
    site sits in a geom-less ``*_sole`` body under the foot's)."""
    body = int(model.site_bodyid[site])
    while body > 0:
        geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] == body and model.geom_contype[g]]
        if geoms:
            return geoms
        body = int(model.body_parentid[body])
    raise SystemExit(f"site {site}: neither its body nor any above it has a collision geom")


def _bottom(model, g: int) -> float:
    """The height of geom ``g``'s lowest point below its centre when the foot is level [m] (sphere, box, capsule,
    else its bounding radius)."""
    import mujoco

    t, size = model.geom_type[g], model.geom_size[g]
    if t == mujoco.mjtGeom.mjGEOM_SPHERE:
        return -float(size[0])
    if t == mujoco.mjtGeom.mjGEOM_BOX:
        return -float(size[2])
    if t == mujoco.mjtGeom.mjGEOM_CAPSULE:
        return -float(size[0] + size[1])
    return -float(model.geom_rbound[g])


if __name__ == "__main__":
    main()
