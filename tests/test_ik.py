"""IK realises the keyframed paths, respects joint limits, and reports unreachable targets."""

from __future__ import annotations

import numpy as np
import pytest

from gaitref.authoring.gait import GaitParams
from gaitref.authoring.ik import IKSettings, solve_path
from gaitref.authoring.keyframes import interpolate, plan_keyframes
from gaitref.errors import IKError
from gaitref.rotations import quat_wxyz_to_rpy, rot_z, yaw_of_quat_wxyz, yaw_quat_xyzw


@pytest.mark.parametrize("robot_name", ["mos", "g1"])
@pytest.mark.parametrize("cmd", [dict(vx=0.4), dict(vx=-0.4), dict(vx=0.2, vy=0.05, wz=0.5)])
def test_solution_reproduces_the_foot_targets(robot_name, cmd, request):
    """Forward kinematics of the solved joints lands the soles on their targets."""
    r = request.getfixturevalue(robot_name)
    p = GaitParams.for_robot(r.spec.gait_defaults, cycles=2, **cmd)
    path = interpolate(p, plan_keyframes(p))
    sol = solve_path(r, path)
    quat = yaw_quat_xyzw(path.base_yaw)
    tol = IKSettings().tolerance
    for k in range(0, len(path.time), 7):
        pos, R = r.sole_poses(r.configuration(path.base_pos[k], quat[k], sol.q[k]))
        np.testing.assert_allclose(pos, path.foot_pos[k], atol=2 * tol)
        np.testing.assert_allclose(R, rot_z(path.foot_yaw[k]), atol=4 * tol)
    assert sol.residual.max() < tol
    assert np.all(sol.q >= r.q_min - 1e-12) and np.all(sol.q <= r.q_max + 1e-12)


def test_only_leg_joints_move(mos):
    """Joints outside the legs stay at the nominal posture."""
    p = GaitParams.for_robot(mos.spec.gait_defaults, vx=0.3, cycles=2)
    sol = solve_path(mos, interpolate(p, plan_keyframes(p)))
    others = np.setdiff1d(np.arange(mos.nj), mos.leg_index.ravel())
    np.testing.assert_array_equal(sol.q[:, others], np.tile(mos.q_nominal[others], (len(sol.q), 1)))


def test_unreachable_target_names_frame_time_and_miss(mos):
    """A far too fast command fails with the frame, its time and the miss distance."""
    p = GaitParams.for_robot(mos.spec.gait_defaults, vx=3.0, cycles=2)
    with pytest.raises(IKError) as info:
        solve_path(mos, interpolate(p, plan_keyframes(p)))
    err = info.value
    assert err.frame >= 0 and err.time == pytest.approx(err.frame * p.dt)
    assert err.residual > IKSettings().tolerance
    assert "out of reach" in str(err) and "mm" in str(err)


def test_body_too_high_is_unreachable(mos):
    """A body height above the straight-leg height cannot be realised."""
    p = GaitParams.for_robot(mos.spec.gait_defaults, body_height=0.5, cycles=2)
    with pytest.raises(IKError):
        solve_path(mos, interpolate(p, plan_keyframes(p)))


def test_yaw_of_quat_wxyz_is_the_yaw_of_quat_wxyz_to_rpy_for_every_quaternion_of_a_batch():
    rng = np.random.default_rng(0)
    q = rng.normal(size=(3, 5, 4))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    yaw = yaw_of_quat_wxyz(q)
    assert yaw.shape == (3, 5)
    for i, j in np.ndindex(3, 5):
        assert yaw[i, j] == pytest.approx(quat_wxyz_to_rpy(q[i, j])[2], abs=1e-12)
