"""Speed schedules for the LP and HP shafts (numerical core, no ROS import).

A `Schedule` is a pure function of schedule time: `setpoint(t)` gives the
(LP, HP) setpoints in rad/s.  Files speak r/min, r/min/s and s.

    from rig_nodes.schedule import load_schedule, load_limits, check_schedule
    s = load_schedule("runup")              # config/schedules/runup.yaml
    check_schedule(s, load_limits())        # raises ConfigError with the reason
    lp, hp = s.setpoint(12.5)               # rad/s
"""

from rig_nodes.schedule.command import SpeedCommand, command_data, command_tag, parse_command
from rig_nodes.schedule.controller import (
                                           COMMAND,
                                           ControllerState,
                                           LoadedGoal,
                                           Outcome,
                                           SpeedController,
)
from rig_nodes.schedule.coupling import IndependentHp, RatioLock, TableLock
from rig_nodes.schedule.limits import (
                                           DEFAULT_LIMITS_FILE,
                                           RotorLimits,
                                           SpeedLimits,
                                           check_schedule,
                                           limits_from_mapping,
                                           load_limits,
)
from rig_nodes.schedule.loader import (
                                           available_schedules,
                                           check_schedule_name,
                                           load_schedule,
                                           load_schedule_file,
                                           parse_schedule,
                                           resolve_schedule_path,
                                           schedule_from_mapping,
)
from rig_nodes.schedule.runner import (
                                           ABORTED,
                                           DONE,
                                           IDLE,
                                           PAUSED,
                                           REJECTED,
                                           RUNNING,
                                           STATES,
                                           ScheduleRunner,
)
from rig_nodes.schedule.schedule import Schedule, linear_move
from rig_nodes.schedule.track import Segment, Track, TrackBuilder
from rig_nodes.schedule.units import RAD_S_PER_RPM, rad_s_to_rpm, rpm_to_rad_s

__all__ = [
    "ABORTED", "COMMAND", "DEFAULT_LIMITS_FILE", "DONE", "IDLE", "LoadedGoal", "PAUSED",
    "RAD_S_PER_RPM",
    "REJECTED", "RUNNING", "STATES", "ControllerState", "IndependentHp", "Outcome",
    "RatioLock", "RotorLimits", "Schedule", "ScheduleRunner", "Segment", "SpeedCommand",
    "SpeedController", "SpeedLimits", "TableLock", "Track", "TrackBuilder",
    "available_schedules", "check_schedule", "check_schedule_name", "command_data",
    "command_tag", "limits_from_mapping",
    "load_limits", "load_schedule", "load_schedule_file", "linear_move", "parse_command",
    "parse_schedule", "rad_s_to_rpm", "resolve_schedule_path", "rpm_to_rad_s",
    "schedule_from_mapping",
]
