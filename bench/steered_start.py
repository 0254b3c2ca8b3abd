"""A steered-clock policy from every start rate: which gait each start settles into, and the critic's choice.

Under ``--clock steered`` training starts episodes at rates drawn from the whole ``--clock-rates`` range
(``rl.env.clock_start``), and a policy may keep more than one gait, each with its own basin of start rates
(on MOS task 2.3: the reference played backwards in time, a forward walk, and the reference as it is, a
backward one). This runs a run's policy (its newest checkpoint, or ``--checkpoint``) deterministically from
``--robots`` start rates spread over the range (the reference's state at phase 0, its velocities scaled by the
rate) and prints, per start, the rate the policy settles at and the base velocity over the last 2 s; then the
rate the critic values most (``critic_start_rate``, what training's evaluations and ``policy.json`` start at
since it was added) and the walking criterion's 20 s evaluation from there and from the reference's rate, 1.
``--sim-to-sim`` runs all of it in ``gaitref play``'s physics instead of the run's.

    python bench/steered_start.py runs/rev/stc/task2.3_... --ref runs/rev/stc/ref_vx-0.40.npz --json start.json

Run alone: three short simulations of 16 robots (about 30 s for MOS).
"""

from __future__ import annotations

import json

import numpy as np
import torch
from policy_args import policy_parser

#: Seconds each start is run for the basin map; the settled rate and velocity are the last SETTLED_S' means.
MAP_S, SETTLED_S = 8.0, 2.0


def main() -> None:
    ap = policy_parser(__doc__)
    ap.add_argument("--sim-to-sim", action="store_true", help="gaitref play's physics instead of the run's")
    args = ap.parse_args()

    from gaitref.authoring import reference
    from gaitref.deploy.player import SIM_TO_SIM_PHYSICS
    from gaitref.robot import load_robot
    from rl.config import TrainConfig
    from rl.env.clock_start import critic_start_rate
    from rl.env.mimic import MimicEnv
    from rl.evaluation.policy import evaluation_env_config, load_runner
    from rl.evaluation.rollout import evaluate_walking
    from rl.runs.folder import load_run_config, run_physics

    robot = load_robot(args.robot)
    ref = reference.load(args.ref, robot)
    saved = load_run_config(args.run)
    cfg = TrainConfig.from_dict(saved["train"])
    if cfg.env.clock != "steered":
        raise SystemExit(f"{args.run} was not trained with --clock steered (its clock: {cfg.env.clock})")
    physics = SIM_TO_SIM_PHYSICS if args.sim_to_sim else run_physics(saved)
    env = MimicEnv(robot, ref, evaluation_env_config(cfg.env, args.robots, max(args.seconds, MAP_S)), seed=cfg.seed,
                   physics=physics)
    runner = load_runner(args.run, env, cfg, args.checkpoint)
    actor = runner.alg.get_policy()

    lo, hi = cfg.env.clock_rate_range
    starts = np.linspace(lo, hi, env.num_envs)
    env.reset_envs(np.arange(env.num_envs), phases=np.zeros(env.num_envs, dtype=np.int64), rates=starts)
    obs = env.get_observations()
    steps, settled = int(round(MAP_S / env.dt)), int(round(SETTLED_S / env.dt))
    rates, vx, up = [], [], np.ones(env.num_envs, dtype=bool)
    with torch.no_grad():
        for _ in range(steps):
            obs, _, dones, _ = env.step(actor(obs))
            rates.append(env.clock_rate.copy())
            vx.append(env.last_quantities.v_base[:, 0].copy())
            up &= ~dones.numpy().astype(bool)  # the episodes outlast the map: a done is a fall
    rates, vx = np.array(rates)[-settled:].mean(axis=0), np.array(vx)[-settled:].mean(axis=0)
    basins = [{"start_rate": float(s), "settled_rate": float(r), "vx_mps": float(v), "stayed_up": bool(u)}
              for s, r, v, u in zip(starts, rates, vx, up, strict=True)]

    choice = critic_start_rate(env, runner.alg.critic)
    reports = {}
    for name, start in (("critic_choice", choice), ("reference_rate", 1.0)):
        env.clock_start_rate = start
        reports[name] = {"start_rate": start, **evaluate_walking(env, actor, args.seconds, seed=cfg.seed).to_dict()}

    where = "play's physics" if args.sim_to_sim else "the run's physics"
    print(f"{args.run.name}: {env.num_envs} robots, {where}; start rate -> settled rate, vx over the last "
          f"{SETTLED_S:g} s of {MAP_S:g}")
    for b in basins:
        print(f"  {b['start_rate']:+.2f} -> {b['settled_rate']:+.2f}, vx {b['vx_mps']:+.3f}"
              f"{'' if b['stayed_up'] else ' (fell)'}")
    for name, rep in reports.items():
        fails = "walks" if rep["walks"] else "; ".join(rep["failed_checks"])
        print(f"  {args.seconds:g} s from {rep['start_rate']:+.2f} ({name.replace('_', ' ')}): vx "
              f"{rep['achieved'][0]:+.3f}, wz {rep['achieved'][2]:+.3f}, falls {rep['falls']}/{rep['envs']}: {fails}")
    if args.json:
        args.json.write_text(json.dumps({"run": args.run.name, "physics": "play" if args.sim_to_sim else "training",
                                         "basins": basins, **reports}, indent=2))


if __name__ == "__main__":
    main()
