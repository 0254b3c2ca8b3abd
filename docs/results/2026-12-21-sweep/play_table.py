"""Print the table of the sweep's policies in `gaitref play`'s physics from their JSON files.

    python docs/results/2026-12-21-sweep/play_table.py [FOLDER]    # FOLDER/play/<run>.json (default: this folder)

Each file is `gaitref play RUN --seconds 20 --no-viewer --json FILE` of one run's final policy (ONNX, play's
physics: 2.5 ms, Newton, 50 solver iterations; one robot from the reference state).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from gaitref.criterion import check_name


def main() -> None:
    folder = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parent
    files = sorted((folder / "play").glob("*.json"))
    if not files:
        raise SystemExit(f"no play/*.json under {folder}")
    print("| run | walks in play's physics | vx, vy, wz | falls | steps/s (ref) | stance slip cm/s "
          "| time at a servo envelope | failed checks |")
    print("|---|---|---|---|---|---|---|---|")
    for f in files:
        w = json.loads(f.read_text())["walk"]
        a = w["achieved"]
        print(f"| {f.stem} | {'yes' if w['walks'] else 'no'} | {a[0]:+.3f}, {a[1]:+.3f}, {a[2]:+.3f} | {w['falls']} "
              f"| {w['step_frequency_hz']:.2f} ({w['reference_step_frequency_hz']:.2f}) "
              f"| {w['stance_slip_mps'] * 100:.1f} | {w['envelope_fraction'] * 100:.0f} % "
              f"| {', '.join(check_name(c) for c in w['failed_checks']) or '-'} |")


if __name__ == "__main__":
    main()
