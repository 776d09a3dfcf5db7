"""Parameters of the speed-command node, each with its bound (no ROS import).

`parse_params` turns the raw values (from `-p name:=value` or a parameter
file, typed dynamically so `hp_ratio:=2` is not a type error) into checked
ones; a bad value raises RigError naming the parameter, the value and the
allowed range, which the node prints as its one error line (exit 2).
`default_rate_rpm_s` is also bounded by the speed limits (SpeedController).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from rig_nodes.schedule.fields import fail, hp_ratio_value, number
from rig_nodes.schedule.gate import MAX_RATE_HZ, MIN_RATE_HZ

#: Longest path parameter, characters (PATH_MAX).
MAX_PATH_CHARS = 4096

#: name: (default, meaning)
PARAMETERS = {
    "publish_rate_hz": (100.0, "speed_setpoint rate, Hz of the node clock; 1..1000"),
    "state_rate_hz": (2.0, "schedule_state heartbeat, Hz of wall time; 0.1..100"),
    "feedback_rate_hz": (2.0, "RunSchedule feedback rate, Hz of wall time; 0.1..100"),
    "default_rate_rpm_s": (100.0, "LP rate of commands without a rate and of the approach to "
                                  "a schedule, r/min/s; lp min_band_rate_rpm_s.."
                                  "max_acceleration_rpm_s"),
    "hp_ratio": (1.5, ("HP/LP ratio of a command that gives only LP; -10..10, not 0 "
                       "(negative: counter-rotating HP)")),
    "max_command_rate_hz": (50.0, "direct commands evaluated per second, Hz of wall time; "
                                  "a newer command replaces a waiting one (dropped); 1..1000"),
    "diagnostics_period_s": (1.0, "period of the /diagnostics report, s of wall time; 0.1..60"),
    "limits_file": ("", "speed limits YAML; \"\" = config/speed_limits.yaml"),
    "schedules_dir": ("", "directory of the named schedules; \"\" = config/schedules"),
}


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


def _rate(name: str, value, low: float, high: float) -> float:
    return number(name, value, low=low, high=high, unit="Hz")


def _path(name: str, value, directory: bool = False) -> str:
    if not isinstance(value, str) or len(value) > MAX_PATH_CHARS:
        raise fail(name, value, f"must be a path (text of at most {MAX_PATH_CHARS} "
                                "characters); \"\" for the default")
    if directory and value and not Path(value).is_dir():
        raise fail(name, value, "must be an existing directory; \"\" for config/schedules")
    return value


def parse_params(raw: dict) -> SpeedNodeParams:
    """Checked parameters; RigError naming the first bad one."""
    return SpeedNodeParams(
        publish_rate_hz=_rate("publish_rate_hz", raw["publish_rate_hz"], 1.0, 1000.0),
        state_rate_hz=_rate("state_rate_hz", raw["state_rate_hz"], 0.1, 100.0),
        feedback_rate_hz=_rate("feedback_rate_hz", raw["feedback_rate_hz"], 0.1, 100.0),
        # the limits bound it further once they are loaded (SpeedController)
        default_rate_rpm_s=number("default_rate_rpm_s", raw["default_rate_rpm_s"], low=0.0,
                                  low_open=True, unit="r/min/s"),
        hp_ratio=hp_ratio_value(raw["hp_ratio"]),
        max_command_rate_hz=_rate("max_command_rate_hz", raw["max_command_rate_hz"],
                                  MIN_RATE_HZ, MAX_RATE_HZ),
        diagnostics_period_s=number("diagnostics_period_s", raw["diagnostics_period_s"],
                                    low=0.1, high=60.0, unit="s"),
        limits_file=_path("limits_file", raw["limits_file"]),
        schedules_dir=_path("schedules_dir", raw["schedules_dir"], directory=True))

