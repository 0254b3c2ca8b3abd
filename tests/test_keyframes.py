"""Keyframes and the interpolated task-space path follow the paper's reference recipe."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import mos_gait

from gaitref.authoring.gait import GaitParams
from gaitref.authoring.keyframes import APEX, LEFT, LIFT_OFF, RIGHT, TOUCH_DOWN, interpolate, plan_keyframes


def _params(**kw) -> GaitParams:
    return mos_gait(**{"cycles": 4, **kw})


def _swing_lengths(p: GaitParams, side: int) -> np.ndarray:
    t = plan_keyframes(p).table
    lo = t[(t[:, 1] == side) & (t[:, 2] == LIFT_OFF)]
    td = t[(t[:, 1] == side) & (t[:, 2] == TOUCH_DOWN) & (t[:, 0] > 0)]
    return np.linalg.norm(td[:, 3:5] - lo[:, 3:5], axis=1)


@pytest.mark.parametrize("vx", [-0.4, 0.15, 0.4])
def test_first_step_is_a_half_step_and_steady_steps_are_symmetric(vx):
    """The first swing is half the steady swing; both feet swing equally afterwards."""
    p = _params(vx=vx)
    left, right = _swing_lengths(p, LEFT), _swing_lengths(p, RIGHT)
    steady = 2 * abs(vx) * p.step_period
    assert left[0] == pytest.approx(steady / 2)
    np.testing.assert_allclose(left[1:], steady, rtol=1e-9)
    np.testing.assert_allclose(right, steady, rtol=1e-9)


def test_each_step_has_lift_off_apex_touch_down():
    """Each foot's frames cycle lift-off, apex, touch-down, strictly in time order."""
    p = _params(vx=0.3)
    t = plan_keyframes(p).table
    for side in (LEFT, RIGHT):
        rows = t[t[:, 1] == side]
        rows = rows[1:] if rows[0, 2] == TOUCH_DOWN else rows  # initial placement of the second foot
        assert np.all(np.diff(rows[:, 0]) > 0)
        kinds = rows[:, 2].reshape(-1, 3)
        np.testing.assert_array_equal(kinds, np.tile([LIFT_OFF, APEX, TOUCH_DOWN], (len(kinds), 1)))
    assert (t[:, 2] == LIFT_OFF).sum() == (t[:, 2] == APEX).sum() == 2 * p.cycles


def test_feet_touch_down_with_zero_vertical_velocity_and_stay_in_bounds():
    """Swing z lies in [0, swing height]; vertical velocity vanishes at touch-down."""
    from gaitref.authoring.keyframes import _foot_spline

    p = _params(vx=0.4)
    kf = plan_keyframes(p)
    path = interpolate(p, kf)
    assert path.foot_pos[:, :, 2].min() >= -1e-12
    assert path.foot_pos[:, :, 2].max() <= p.swing_height * (1 + 1e-9)
    for side in (LEFT, RIGHT):
        s = _foot_spline(p, kf, side)
        rows = kf.table[(kf.table[:, 1] == side) & (kf.table[:, 2] == TOUCH_DOWN) & (kf.table[:, 0] > 0)]
        np.testing.assert_allclose(s(rows[:, 0], 1), 0.0, atol=1e-9)


def test_contact_schedule_matches_foot_height():
    """A foot above the ground is never marked in contact, and one foot is always down."""
    p = _params(vx=0.4)
    path = interpolate(p, plan_keyframes(p))
    assert not np.any(path.contact & (path.foot_pos[:, :, 2] > 1e-9))
    assert np.all(path.contact.any(axis=1))
    assert (~path.contact).any()


def test_phase_advances_once_per_cycle():
    """Phase lies in [0, 1), increases within a cycle and wraps once per cycle."""
    p = _params(vx=0.2)
    phase = interpolate(p, plan_keyframes(p)).phase
    assert phase.min() >= 0 and phase.max() < 1
    wraps = np.flatnonzero(np.diff(phase) < 0)
    assert len(wraps) == p.cycles - 1
    np.testing.assert_allclose(phase[1 : p.frames_per_cycle], np.arange(1, p.frames_per_cycle) / p.frames_per_cycle)


def test_body_height_fixed_and_command_tracked_after_the_first_step():
    """The body stays at body_height and moves at the commanded velocity from the end of the first step."""
    p = _params(vx=0.3, vy=0.05)
    path = interpolate(p, plan_keyframes(p))
    np.testing.assert_allclose(path.base_pos[:, 2], p.body_height)
    steady = path.time >= p.step_period
    np.testing.assert_allclose(path.base_lin_vel[steady, :2], np.tile([0.3, 0.05], (steady.sum(), 1)), atol=1e-9)


@pytest.mark.parametrize("cmd", [dict(vx=0.4), dict(vx=-0.4), dict(vx=0.2, vy=0.05, wz=0.6)])
def test_reference_starts_at_rest_centred_between_the_feet(cmd):
    """The first frame is a standing posture: body at rest above the midpoint of the feet, same heading."""
    p = _params(**cmd)
    path = interpolate(p, plan_keyframes(p))
    np.testing.assert_allclose(path.base_lin_vel[0], 0.0, atol=1e-12)
    np.testing.assert_allclose(path.base_ang_vel[0], 0.0, atol=1e-12)
    np.testing.assert_allclose(path.base_pos[0, :2], path.foot_pos[0, :, :2].mean(axis=0), atol=1e-12)
    np.testing.assert_allclose(path.base_yaw[0], path.foot_yaw[0], atol=1e-12)


def test_turning_reference_yaws_body_and_feet():
    """With wz, the body yaw grows at wz and each foot lands with the body's heading."""
    p = _params(vx=0.2, wz=0.8)
    path = interpolate(p, plan_keyframes(p))
    steady = path.time >= p.step_period
    np.testing.assert_allclose(path.base_yaw[steady], 0.8 * path.time[steady], atol=1e-9)
    assert path.foot_yaw[-1].min() > 0.5 * 0.8 * path.time[-1]


@pytest.mark.parametrize("vy, wz, first", [(0.1, 0.0, LEFT), (-0.1, 0.0, RIGHT), (0.0, -0.5, RIGHT), (0.0, 0.0, LEFT)])
def test_first_swing_foot_leads_the_motion(vy, wz, first):
    """The first step is taken by the foot on the side of the lateral or turning command."""
    t = plan_keyframes(_params(vy=vy, wz=wz)).table
    first_lift = t[t[:, 2] == LIFT_OFF][0]
    assert int(first_lift[1]) == first


def _sideways_gap_m(path) -> np.ndarray:
    """(n,) the left sole's offset from the right one along the body's left axis [m]."""
    d = path.foot_pos[:, 0, :2] - path.foot_pos[:, 1, :2]
    return -np.sin(path.base_yaw) * d[:, 0] + np.cos(path.base_yaw) * d[:, 1]


@pytest.mark.parametrize("vx, vy", [(0.0, 0.15), (0.0, -0.15), (0.3, 0.2), (-0.3, -0.1)])
def test_a_sideways_walk_never_brings_the_feet_closer_than_the_spacing(vx, vy):
    """The trailing foot closes to foot_spacing and the leading one opens to foot_spacing + 2 |vy| T: the gap
    swings by the step's lateral travel on the outer side of the spacing, never inside it (the symmetric
    placement closed it to foot_spacing - |vy| T, where MOS's legs pass through each other)."""
    p = _params(vx=vx, vy=vy)
    gap = _sideways_gap_m(interpolate(p, plan_keyframes(p)))
    assert gap.min() >= p.foot_spacing - 1e-9
    steady = gap[p.frames_per_cycle:]
    assert steady.min() == pytest.approx(p.foot_spacing, abs=1e-9)
    assert steady.max() == pytest.approx(p.foot_spacing + 2 * abs(vy) * p.step_period, abs=1e-9)


def test_a_walk_without_sideways_command_keeps_the_feet_at_the_spacing():
    """vy = 0: the feet stay foot_spacing apart, whatever vx and wz."""
    for cmd in (dict(vx=0.4), dict(vx=0.0, wz=0.0), dict(vx=-0.2)):
        p = _params(**cmd)
        np.testing.assert_allclose(_sideways_gap_m(interpolate(p, plan_keyframes(p))), p.foot_spacing, atol=1e-9)
