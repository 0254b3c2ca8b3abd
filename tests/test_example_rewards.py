"""Every reward file under examples/ is one `gaitref train --rewards` accepts: known groups and terms, and
r^I / r^P within Eq. 4's bounds, ramps on terms they set (the checks RewardConfig makes when it is built)."""

from __future__ import annotations

from pathlib import Path

import pytest

from gaitref.errors import GaitrefError
from gaitref.validate import read_toml
from rl.rewards.terms import GROUPS, TERMS, default_rewards

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
REWARD_FILES = sorted(p for p in EXAMPLES.glob("*.toml")
                      if set(read_toml(p, GaitrefError, "example")) <= {*GROUPS, "ramp"})


def test_there_are_reward_examples() -> None:
    names = {p.name for p in REWARD_FILES}
    assert {"stance_and_speed.toml", "stance_smooth.toml", "fine_tracking.toml"} <= names


@pytest.mark.parametrize("path", REWARD_FILES, ids=lambda p: p.name)
def test_reward_example_builds(path: Path) -> None:
    groups = read_toml(path, GaitrefError, "rewards file")
    cfg = default_rewards().with_groups(groups)
    for group, scales in groups.items():
        if group == "ramp":  # "group.term" = [final, start, end], checked when the config is built
            assert set(cfg.ramp) == set(scales)
            continue
        assert set(scales) <= set(TERMS), f"{path.name}: unknown terms in [{group}]"
        assert getattr(cfg, group) == scales
