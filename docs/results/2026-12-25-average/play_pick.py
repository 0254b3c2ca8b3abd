"""`gaitref play` of one candidate of a run that the run did not export (a checkpoint or an average a selection rule
picks when scored again): copies the run's config, library and that file into a scratch folder, exports it there
(rl.runs.export.export_checkpoint) and plays the export in play's sim-to-sim physics.

    python play_pick.py RUN CANDIDATE_FILE OUT.json [--command 0.3,0,0] [--seconds 20]
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run", type=Path)
    ap.add_argument("candidate", help="a file of RUN/checkpoints: model_<N>.pt or average_<A>-<B>.pt")
    ap.add_argument("json", type=Path, help="where gaitref play --json writes")
    ap.add_argument("--command", default="0.3,0,0")
    ap.add_argument("--seconds", default="20")
    args = ap.parse_args()

    from gaitref.authoring.library import load_with_robot
    from rl.runs.export import export_checkpoint
    from rl.runs.folder import read_checkpoint

    src = args.run / "checkpoints" / args.candidate
    it = read_checkpoint(src)["iter"]
    with tempfile.TemporaryDirectory() as tmp:
        copy = Path(tmp) / args.run.name
        (copy / "checkpoints").mkdir(parents=True)
        for name in ("config.json", "library.npz"):
            shutil.copy(args.run / name, copy / name)
        shutil.copy(src, copy / "checkpoints" / f"model_{it}.pt")
        lib, robot = load_with_robot(copy / "library.npz")
        export_checkpoint(robot, lib, copy)
        p = subprocess.run([sys.executable, "-m", "gaitref_cli.main", "play", str(copy), "--command", args.command,
                            "--seconds", args.seconds, "--no-viewer", "--json", str(args.json)],
                           capture_output=True, text=True)
        print(p.stdout + p.stderr, end="")
        raise SystemExit(p.returncode)


if __name__ == "__main__":
    main()
