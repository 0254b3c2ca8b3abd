"""Step length and cadence of each run's final policy (its play_sim_to_sim.json, `gaitref play RUN --seconds 10
--json`) against the reference's (policy.json's gait) and the target's: where the speed deficit comes from.

    python speed_deficit.py RUN_FOLDER ... > speed_deficit.json
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

rows = []
for folder in map(Path, sys.argv[1:]):
    play = json.loads((folder / "play_sim_to_sim.json").read_text())
    policy = json.loads((folder / "policy.json").read_text())
    w = play["walk"]
    vx = play["segments"][0]["achieved"][0]
    steps_hz = w["step_frequency_hz"]
    gait = policy["gait"]
    ref_hz = 1.0 / gait["step_period_s"]
    imitated_hz = 1.0 / gait["imitated_step_period_s"]
    target = policy["target"][0]
    rows.append({
        "run": folder.name, "target_vx": target, "achieved_vx": vx, "fell_at_s": play["fell_at_s"],
        "step_hz": steps_hz, "reference_step_hz": ref_hz, "imitated_step_hz": imitated_hz,
        "step_length_m": vx / steps_hz if steps_hz else None,
        "reference_step_length_m": 0.4 / ref_hz,  # every run here imitates the vx = 0.4 m/s reference
        "target_step_length_at_reference_cadence_m": target / ref_hz,
        "envelope_fraction": w["envelope_fraction"],
    })
print(json.dumps(rows, indent=2))
