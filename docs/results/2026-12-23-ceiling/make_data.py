"""Assembles data/, the sweep folder `gaitref sweep report` reads for docs/reproduction.md: issue 26's weighting
grid (data/sweep.toml, a copy of examples/weighting_grid.toml) with task 2.2's runs in the setting of 2026-12-23
(this folder's runs) and tasks 1.2 and 2.3 from ../2026-12-21-sweep/data (their setting unchanged).

Task 2.2's runs were trained by bench/bench_learning.py, not `gaitref sweep run`; each is taken only if its saved
training config is the sweep's for that run (rl.sweeps.sweep.train_config) in everything but the iteration cap
(the minutes bind first) and the checkpoint interval, and its final evaluation is bench.json's 20 s evaluation of 16
robots, the sweep's final_eval.json. Needs the runs (runs/k8, and runs/k9 for DM0.2, trained 2026-12-23 evening;
not committed); the result is committed. Each run is looked up in the roots in the order given.

    python docs/results/2026-12-23-ceiling/make_data.py runs/k8 runs/k9
"""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
OLD = HERE.parent / "2026-12-21-sweep" / "data" / "runs"
#: keys of the training config that do not change a run's trajectory: the cap on iterations (the wall-time limit
#: stops every run first) and how often checkpoints are written
IGNORED = {"iterations", "save_interval"}


def _plain(v):
    return json.loads(json.dumps(v))  # tuples to lists, as in config.json


def main() -> None:
    from rl.sweeps.sweep import FINAL_EVAL, read_sweep, selected, train_config

    roots = [Path(a) for a in sys.argv[1:]]
    if not roots:
        raise SystemExit("usage: make_data.py RUNS_ROOT [RUNS_ROOT ...]")
    data = HERE / "data"
    spec = read_sweep(data / "sweep.toml")
    out = data / "runs"
    if out.exists():
        shutil.rmtree(out)
    out.mkdir()
    for old in sorted(OLD.iterdir()):
        if not old.name.startswith("2.2_"):
            shutil.copytree(old, out / old.name)
    for run in selected(spec, "2.2_*"):
        weighting, seed = run.weighting, run.seed
        name = "t22_ceil" if weighting == "ada" else f"t22_ceil_{weighting}"
        found = [r for root in roots for r in sorted((root / name).glob(f"task2.2_*_{weighting}_seed{seed}"))
                 if (r / "bench.json").is_file()]
        if not found:
            print(f"{run.name}: not run (or not finished)")
            continue
        src = found[0]
        saved = json.loads((src / "config.json").read_text())["train"]
        want = _plain(train_config(spec, run, 0).to_dict())
        differ = sorted(k for k in set(want) | set(saved) if k not in IGNORED and want.get(k) != saved.get(k))
        if differ:
            raise SystemExit(f"{src}: trained otherwise than the sweep's {run.name} ({', '.join(differ)})")
        dst = out / run.name
        dst.mkdir()
        for name in ("config.json", "progress.csv", "walking.json"):
            shutil.copy2(src / name, dst / name)
        (dst / FINAL_EVAL).write_text(json.dumps(json.loads((src / "bench.json").read_text())["eval_20s"], indent=1))
        print(f"{run.name}: from {src}")


if __name__ == "__main__":
    main()
