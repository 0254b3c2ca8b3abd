"""Criterion v2 on synthetic gaits: each loophole of version 1 fails with its own message; the reference's
own kinematic gait passes (the shipped policy's real rollout is in tests/test_player.py)."""

from __future__ import annotations

import numpy as np
import pytest

from gaitref.criterion import Samples, check_name, roll_pitch, summarize

DT, PERIOD, DS, SWING_H = 0.02, 0.3, 0.2, 0.04


def gait(*, seconds: float = 10.0, n: int = 4, swing_feet=(0, 1), air_s=(0.24, 0.24), slip_mps: float = 0.0,
         wz: float = 0.0, pitch_rad: float = 0.0, stance_hop_every_s: float | None = None,
         v: float = 0.4) -> Samples:
    """``n`` identical robots stepping once per ``PERIOD``: step i swings foot ``swing_feet[i % len]`` for
    ``air_s`` of that foot (an arc of ``SWING_H``); stance soles slide at ``slip_mps``; base yaw rate ``wz``,
    pitch ``pitch_rad``; with ``stance_hop_every_s``, the stance foot leaves the floor for 40 ms that often."""
    steps = int(round(seconds / DT))
    s = Samples.empty(steps, n)
    xy = np.zeros((2, 2))
    xy[1, 1] = -0.09
    half = np.sin(pitch_rad / 2)
    quat = np.tile([np.cos(pitch_rad / 2), 0.0, half, 0.0], (n, 1))
    for k in range(steps):
        t = k * DT
        i = int(t // PERIOD)
        foot = swing_feet[i % len(swing_feet)]
        into = t - i * PERIOD
        air = air_s[foot]
        start = (PERIOD - air) / 2
        contact = np.ones(2, dtype=bool)
        z = np.zeros(2)
        if start <= into < start + air:
            contact[foot] = False
            z[foot] = SWING_H * np.sin(np.pi * (into - start) / air)
            xy[foot, 0] += 2 * v * PERIOD * DT / air  # the swing foot moves ahead of the body
        if stance_hop_every_s and (t % stance_hop_every_s) < 2 * DT - 1e-9:
            contact[1 - foot] = False
        xy[contact, 0] += slip_mps * DT
        s.record(k, up=np.ones(n, dtype=bool), v_base=np.tile([v, 0.0, 0.0], (n, 1)),
                 w_base=np.tile([0.0, 0.0, wz], (n, 1)), contact=np.tile(contact, (n, 1)), foot_z=np.tile(z, (n, 1)),
                 q=np.zeros((n, 3)), q_ref=np.zeros((n, 3)), torque=np.zeros((n, 3)), torque_limit=np.ones(3),
                 qd=np.zeros((n, 3)), v_max=np.ones(3), foot_xy=np.tile(xy, (n, 1, 1)), base_quat_wxyz=quat)
    return s


def judge_gait(samples: Samples) -> list[str]:
    rep = summarize(samples, dt=DT, target=np.array([0.4, 0.0, 0.0]), step_period_s=PERIOD, swing_height_m=SWING_H,
                    double_support=DS)
    return rep.failed_checks


def test_an_alternating_walk_passes():
    assert judge_gait(gait()) == []


@pytest.mark.parametrize(("name", "kw", "message"), [
    ("one-legged hopper", {"swing_feet": (0,)}, "alternation: the left foot makes 100 %"),
    ("limper", {"air_s": (0.15, 0.285)}, "left/right symmetry"),
    ("slider", {"slip_mps": 0.1}, "sliding"),
    ("circler", {"wz": 0.12}, "heading"),
    ("shuffler", {"air_s": (0.06, 0.06)}, "hops"),
    ("stance-foot hopper", {"stance_hop_every_s": 0.6}, "hops"),
    ("leaner", {"pitch_rad": 0.25}, "upright: mean |pitch|"),
])
def test_each_loophole_of_version_1_fails_with_its_own_message(name, kw, message):
    failed = judge_gait(gait(**kw))
    assert any(f.startswith(message) for f in failed), (name, failed)


def test_hops_are_not_steps():
    """A stance foot lifted for 40 ms is a hop: the step frequency stays the alternating walk's."""
    from gaitref.criterion import WalkCriterion

    plain = summarize(gait(), dt=DT, target=np.array([0.4, 0, 0]), step_period_s=PERIOD, swing_height_m=SWING_H,
                      double_support=DS)
    hopping = summarize(gait(stance_hop_every_s=0.6), dt=DT, target=np.array([0.4, 0, 0]), step_period_s=PERIOD,
                        swing_height_m=SWING_H, double_support=DS)
    assert hopping.step_frequency_hz == pytest.approx(plain.step_frequency_hz)
    assert hopping.hop_rate_hz == pytest.approx(1 / 0.6, rel=0.05)
    assert hopping.hop_rate_hz > WalkCriterion().hop_rate_max_hz


@pytest.mark.parametrize("kw", [{}, {"stance_hop_every_s": 0.6}, {"air_s": (0.06, 0.06)}, {"air_s": (0.15, 0.285)}])
def test_the_per_step_hop_rule_counts_what_the_criterion_counts(kw):
    """The hops reward term's rule (hops_now, one control step at a time, as the environment runs it) finds the
    hops the criterion's summary finds over the whole recording."""
    from gaitref.criterion import step_air_samples
    from gaitref.simulation.contacts import hops_now

    s = gait(**kw)
    min_step = step_air_samples(dt=DT, step_period_s=PERIOD, double_support=DS)
    air, hops = np.zeros((s.contact.shape[1], 2), dtype=int), 0
    for contact in s.contact:
        hop, air = hops_now(contact, air, min_step)
        hops += int(hop.sum())
    rep = summarize(s, dt=DT, target=np.array([0.4, 0, 0]), step_period_s=PERIOD, swing_height_m=SWING_H,
                    double_support=DS)
    assert hops / (s.contact.shape[1] * rep.seconds) == pytest.approx(rep.hop_rate_hz)
    assert (hops > 0) == (rep.hop_rate_hz > 0) == bool(kw.get("stance_hop_every_s") or kw.get("air_s") == (0.06, 0.06))


def test_the_reference_kinematic_gait_passes(mos_ref_04):
    """The casual reference's own contacts and sole paths, at its commanded velocity, walk by the criterion."""
    ref = mos_ref_04
    start, stop = ref.meta["steady_cycle"]
    reps = 3
    contact = np.tile(ref.contact[start:stop], (reps, 1))[:, None]
    feet = np.concatenate([ref.foot_pos[start:stop] + np.array([c * ref.gait.vx * 2 * ref.gait.step_period, 0, 0])
                           for c in range(reps)])[:, None]
    steps = len(contact)
    s = Samples.empty(steps, 1)
    for k in range(steps):
        s.record(k, up=np.ones(1, dtype=bool), v_base=np.array([[ref.gait.vx, 0, 0]]), w_base=np.zeros((1, 3)),
                 contact=contact[k], foot_z=feet[k, :, :, 2], q=np.zeros((1, 2)), q_ref=np.zeros((1, 2)),
                 torque=np.zeros((1, 2)), torque_limit=np.ones(2), qd=np.zeros((1, 2)), v_max=np.ones(2),
                 foot_xy=feet[k, :, :, :2], base_quat_wxyz=np.array([[1.0, 0, 0, 0]]))
    rep = summarize(s, dt=ref.dt, target=np.array([ref.gait.vx, 0, 0]), step_period_s=ref.gait.step_period,
                    swing_height_m=ref.gait.swing_height, double_support=ref.gait.double_support)
    assert rep.failed_checks == [], rep.failed_checks
    assert rep.alternation == 1.0 and rep.hop_rate_hz == 0.0 and rep.stance_slip_mps < 1e-6


def test_roll_and_pitch_of_a_quaternion():
    half = 0.1
    q = np.array([[np.cos(half), np.sin(half), 0, 0], [np.cos(half), 0, np.sin(half), 0]])
    np.testing.assert_allclose(roll_pitch(q), [[0.2, 0.0], [0.0, 0.2]], atol=1e-12)


def test_each_failed_check_has_a_short_name_for_tables():
    fallen = gait()
    fallen.valid[:, 0] = False  # one robot of four down from the start
    names = {kw_name: [check_name(m) for m in judge_gait(s)] for kw_name, s in (
        ("fallen", fallen), ("slider", gait(slip_mps=0.1)), ("circler", gait(wz=0.12)),
        ("shuffler", gait(air_s=(0.06, 0.06))), ("limper", gait(air_s=(0.15, 0.285))))}
    assert names["fallen"][0] == "falls", names
    assert "sliding" in names["slider"] and "heading" in names["circler"] and "hops" in names["shuffler"], names
    assert "left/right" in names["limper"], names
    assert all(n and " " not in n and ":" not in n for ns in names.values() for n in ns), names
