"""Fixtures shared by the unit tests (no ROS)."""

import pytest

from rig_nodes.schedule import SpeedController, load_limits


@pytest.fixture
def settled():
    """A speed controller that has reached LP 2000 / HP 3000 r/min by a valid command."""
    c = SpeedController(load_limits(), default_rate_rpm_s=100.0, hp_ratio=1.5)
    assert c.command([2000.0], now=0.0).accepted
    c.update(100.0)
    return c
