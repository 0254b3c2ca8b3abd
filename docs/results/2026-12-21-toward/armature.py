"""The armature's share (``bench/armature_share.py``) of this folder's ``*_armature.json``, as a table.

    python docs/results/2026-12-21-toward/armature.py
"""

from __future__ import annotations

import json
from pathlib import Path

HERE = Path(__file__).parent


def main() -> None:
    print("| run | armature x | vx | steps/s | step length m | falls | at the envelope | rotor share of torque "
          "(all / at the envelope) | at the envelope without the rotor's torque |")
    print("|---|---|---|---|---|---|---|---|---|")
    for p in sorted(HERE.glob("*_armature.json")):
        d = json.loads(p.read_text())
        for r in d["rows"]:
            print(f"| {p.stem[: -len('_armature')]} | {r['armature_scale']:.2f} | {r['vx_mps']:+.3f} | "
                  f"{r['step_frequency_hz']:.2f} | {r['step_length_m']:.3f} | {r['falls']} | "
                  f"{r['envelope_fraction']:.2f} | {r['rotor_torque_share']:.2f} / "
                  f"{r['rotor_torque_share_at_envelope']:.2f} | {r['envelope_fraction_without_rotor_torque']:.2f} |")


if __name__ == "__main__":
    main()
