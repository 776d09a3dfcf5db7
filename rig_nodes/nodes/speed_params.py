"""Parameters of the speed-command node as one checked value (no ROS import).

The schema (default, bound, unit, meaning, live) is `rig_nodes.parameters.SPEED_COMMAND`;
`parse_params` checks raw values (from ``-p name:=value`` or a parameter file, typed
dynamically so ``hp_ratio:=2`` is not a type error) against it. A bad value raises
RigError naming the parameter, the value and the allowed range, which the node prints
as its one error line (exit 2). `default_rate_rpm_s` is also bounded by the speed
limits (SpeedController).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from rig_nodes.parameters import SPEED_COMMAND


@dataclass(frozen=True)
class SpeedNodeParams:
    publish_rate_hz: float
    state_rate_hz: float
    feedback_rate_hz: float
    default_rate_rpm_s: float
    hp_ratio: float
    max_command_rate_hz: float
    diagnostics_period_s: float
    limits_file: str            # "" = the default
    schedules_dir: str          # "" = the default
    peers: tuple[str, ...]


def parse_params(raw: Mapping[str, Any]) -> SpeedNodeParams:
    """Checked parameters (missing ones at their default); RigError naming the first bad
    one."""
    return SpeedNodeParams(**SPEED_COMMAND.validate(raw))
