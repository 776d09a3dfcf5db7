"""Schedules of a counter-rotating HP spool: a negative ratio or table gives a negative
HP track; the speed limits bound its magnitude (max speed, rate, forbidden bands), and
a spool that would change its sense of rotation is refused."""

from __future__ import annotations

import pytest

from rig_nodes.errors import ConfigError
from rig_nodes.schedule import check_schedule, load_limits, parse_schedule

SWEEP = "lp: {{start: 1800, segments: [{{kind: ramp, to: {to}, rate: 100}}]}}\nhp: {hp}\n"


def checked(text: str):
    schedule = parse_schedule(text)
    check_schedule(schedule, load_limits())
    return schedule


def test_a_negative_ratio_gives_a_negative_hp_track():
    s = checked(SWEEP.format(to=2600, hp="{ratio: -1.5}"))
    assert s.hp.rpm == pytest.approx((-2700.0, -3900.0))
    assert s.setpoint(4.0)[1] == pytest.approx(-1.5 * s.setpoint(4.0)[0], rel=1e-12)


def test_a_negative_table_is_followed_linearly():
    s = checked(SWEEP.format(to=2600, hp="{table: [[0, 0], [2000, -3000], [3000, -4500]]}"))
    # 1800 -> -2700, the table point 2000 -> -3000, 2600 -> -3900 r/min
    assert s.hp.rpm == pytest.approx((-2700.0, -3000.0, -3900.0))


@pytest.mark.parametrize("hp,to,message", [
    # |HP| 2.1 x 6000 = 12 600 r/min > hp.max_speed_rpm 9900 (speed_limits.yaml)
    ("{ratio: -2.1}", 6000, "hp speed 12600 r/min exceeds speed limit hp.max_speed_rpm"),
    # |HP| ends at 1.5 x 2400 = 3600 r/min, inside the hp band [3335, 3690]
    ("{ratio: -1.5}", 2400, "hp ends at 3600 r/min inside forbidden band [3335, 3690]"),
    ("{table: [[0, 0], [2000, -3000], [3000, 4000]]}", 2600,
     "hp.table = [[0, 0], [2000, -3000], [3000, 4000]]: HP must not change sign"),
])
def test_limits_bound_the_magnitude_of_a_backward_hp(hp, to, message):
    with pytest.raises(ConfigError) as err:
        checked(SWEEP.format(to=to, hp=hp))
    assert message in str(err.value)
