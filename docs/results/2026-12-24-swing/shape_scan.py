"""The scan the swing library's gait shape was picked from (2026-12-24): for each of 36 MOS gait shapes (body height,
step period, swing height, double support), the straight references at vx* 0, -0.4, +0.4 and +0.5 m/s
(`gaitref.authoring.reference.make_reference`, 10 cycles), their knee-pitch peak speed over the MX-64's no-load
speed and their peak static stance knee torque over its stall torque (`bench/cycle_demand.py`'s
`stance_torque_nm`, on the reference's own frames). Kinematics only, a few seconds:

    python docs/results/2026-12-24-swing/shape_scan.py > docs/results/2026-12-24-swing/shape_scan.txt
"""

from __future__ import annotations

import itertools
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT / "bench"))

from cycle_demand import stance_torque_nm  # noqa: E402

from gaitref.authoring.gait import GaitParams  # noqa: E402
from gaitref.authoring.reference import make_reference  # noqa: E402
from gaitref.errors import GaitrefError  # noqa: E402
from gaitref.robot import load_robot  # noqa: E402
from gaitref.rotations import yaw_of_quat_wxyz  # noqa: E402


class _Frames:
    """A reference's frames in the shape stance_torque_nm reads (base position and yaw, joints, contact)."""

    def __init__(self, ref) -> None:
        q = ref.base_quat_xyzw
        self.base_pos, self.joint_pos, self.contact = ref.base_pos, ref.joint_pos, ref.contact
        self.base_yaw = yaw_of_quat_wxyz(np.concatenate([q[:, 3:], q[:, :3]], axis=1))


def main() -> None:
    robot = load_robot("mos")
    names = list(robot.joint_names)
    knees = [names.index("left_knee_pitch"), names.index("right_knee_pitch")]
    print("shape: knee peak speed / no-load, static stance knee torque / stall at vx* 0 / -0.4 / +0.4 / +0.5")
    for bh, per, sh, ds in itertools.product((0.375, 0.38, 0.385), (0.3, 0.35), (0.025, 0.03, 0.04), (0.1, 0.2)):
        cells = []
        for vx in (0.0, -0.4, 0.4, 0.5):
            p = GaitParams.for_robot(robot.spec.gait_defaults, vx=vx, body_height=bh, step_period=per,
                                     swing_height=sh, double_support=ds)
            try:
                ref = make_reference(robot, p, explain=False)
            except GaitrefError:
                cells.append("  out of reach  ")
                continue
            speed = np.abs(ref.joint_vel[:, knees]).max() / robot.v_max[knees].min()
            tau = np.abs(stance_torque_nm(robot, _Frames(ref))[:, knees]).max() / robot.tau_max[knees].min()
            cells.append(f"{speed * 100:4.0f} % / {tau * 100:3.0f} %")
        print(f"body {bh:.3f} m, period {per:.2f} s, swing {sh:.3f} m, double support {ds:.1f}: " + "  ".join(cells))


if __name__ == "__main__":
    main()
