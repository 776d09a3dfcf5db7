"""Direct speed commands: the `data` of a std_msgs/Float64MultiArray, r/min.

    [lp]              LP target; HP locked to LP by the node's hp_ratio
    [lp, hp]          both targets
    [lp, hp, rate]    both targets, LP ramp rate r/min/s

Both shafts ramp from the current setpoint and arrive together: LP moves at
the rate (the node's default rate if none is given) and HP in step; if LP
does not change, HP moves at the rate.

An array of more than 3 values is refused unread (only its length is looked
at) and named by its first values and its length.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from rig_nodes.errors import RigError
from rig_nodes.validation import non_negative, number, positive

_FIELDS = ("lp", "hp", "rate")
#: Values of a command array; longer arrays are refused.
MAX_COMMAND_VALUES = len(_FIELDS)


@dataclass(frozen=True)
class SpeedCommand:
    lp_rpm: float
    hp_rpm: float | None          # None: locked to LP by the node's ratio
    rate_rpm_s: float | None      # None: the node's default rate

    def targets(self, hp_ratio: float) -> tuple[float, float]:
        hp = self.hp_rpm if self.hp_rpm is not None else hp_ratio * self.lp_rpm
        return self.lp_rpm, hp


def command_tag(data: Sequence[float]) -> str:
    """How a command is named in acknowledgements (`rig speed` matches on this).

    Bounded: a longer array than a command can be is named by its first values.
    """
    shown = ", ".join(f"{float(v):g}" for v in data[:MAX_COMMAND_VALUES])
    if len(data) > MAX_COMMAND_VALUES:
        shown += f", ... ({len(data)} values)"
    return f"speed command [{shown}]"


def parse_command(data: Sequence[float]) -> SpeedCommand:
    """Validate a command array; errors name the element, its value and the rule."""
    if not 1 <= len(data) <= MAX_COMMAND_VALUES:
        raise RigError(f"data has {len(data)} elements: expected [lp r/min], [lp, hp] or "
                       "[lp, hp, rate r/min/s]")
    values = list(data)
    lp = non_negative("data[0] (lp)", values[0], "r/min")
    # HP may be negative: a counter-rotating spool (the limits bound its magnitude)
    hp = number("data[1] (hp)", values[1], unit="r/min") if len(values) > 1 else None
    rate = positive("data[2] (rate)", values[2], "r/min/s") if len(values) > 2 else None
    return SpeedCommand(lp, hp, rate)


def command_data(lp_rpm: float, hp_rpm: float | None = None,
                 rate_rpm_s: float | None = None) -> list[float]:
    """The array for a command (used by `rig speed`); a rate needs an explicit HP."""
    if rate_rpm_s is not None and hp_rpm is None:
        raise RigError("a ramp rate needs an HP target too: give hp (e.g. ratio x lp)")
    data = [float(lp_rpm)]
    if hp_rpm is not None:
        data.append(float(hp_rpm))
    if rate_rpm_s is not None:
        data.append(float(rate_rpm_s))
    return data
