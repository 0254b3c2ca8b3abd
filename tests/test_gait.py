"""Gait parameters are validated on construction."""

from __future__ import annotations

import pytest
from conftest import mos_gait

from gaitref.authoring.gait import GaitParams
from gaitref.errors import GaitParamError


@pytest.mark.parametrize(
    "changes, match",
    [
        ({"step_period": -0.25}, "step_period"),
        ({"step_period": 0.0}, "step_period"),
        ({"double_support": 0.9}, "double_support"),
        ({"swing_height": 0.0}, "swing_height"),
        ({"body_height": -1.0}, "body_height"),
        ({"foot_spacing": 0.0}, "foot_spacing"),
        ({"cycles": 1}, "cycles"),
        ({"cycles": 2.5}, "cycles"),
        ({"step_period": 0.255}, "multiple of dt"),
        ({"vx": float("nan")}, "finite"),
    ],
)
def test_invalid_parameters_raise_with_the_field_named(changes, match):
    """Each invalid value raises GaitParamError naming the offending field."""
    with pytest.raises(GaitParamError, match=match):
        mos_gait(**changes)


def test_unknown_keys_are_errors():
    """from_dict rejects keys that are not parameters."""
    with pytest.raises(GaitParamError, match="unknown"):
        GaitParams.from_dict({"vx": 0.1, "speed": 3})


def test_the_shape_has_no_default_but_the_robots():
    """A gait's shape comes from a robot's [gait]: leaving a shape value out is an error naming it."""
    with pytest.raises(GaitParamError, match="swing_height"):
        GaitParams.from_dict({k: v for k, v in mos_gait().to_dict().items() if k != "swing_height"})
    with pytest.raises(TypeError):
        GaitParams(vx=0.4)


def test_derived_timing():
    """A cycle is two steps; frame counts follow from dt."""
    p = mos_gait(step_period=0.25, cycles=4, dt=0.02)
    assert p.cycle_period == 0.5
    assert p.frames_per_cycle == 25
    assert p.n_frames == 100
    assert p.duration == pytest.approx(2.0)


def test_robot_defaults_with_overrides():
    """for_robot takes the robot's defaults and ignores None overrides."""
    shape = {"step_period": 0.3, "double_support": 0.2, "swing_height": 0.05, "body_height": 0.4, "foot_spacing": 0.1}
    p = GaitParams.for_robot(shape, vx=0.2, swing_height=None)
    assert (p.step_period, p.swing_height, p.vx) == (0.3, 0.05, 0.2)
