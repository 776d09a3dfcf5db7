"""The speed node's brain, free of ROS: direct commands, schedule runs,
pause/resume/abort, and the state reported on /rig/schedule_state.

Every request returns an `Outcome` (accepted or not, one-line message, the
state to publish now); nothing raises to the caller, and a rejected request
leaves the setpoint where it was.  Requests are bounded before any work
(rig_nodes/schedule/bounds.py) and messages never quote more than an excerpt
of the input.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from rig_nodes.errors import RigError
from rig_nodes.paths import SCHEDULES_DIR
from rig_nodes.schedule.bounds import MAX_NAME_CHARS, bounded, clip, excerpt
from rig_nodes.schedule.command import command_tag, parse_command
from rig_nodes.schedule.fields import hp_ratio_value
from rig_nodes.schedule.limits import SpeedLimits, check_schedule
from rig_nodes.schedule.loader import load_schedule_file, parse_schedule, resolve_schedule_path
from rig_nodes.schedule.runner import DONE, IDLE, PAUSED, REJECTED, RUNNING, ScheduleRunner
from rig_nodes.schedule.schedule import Schedule, linear_move
from rig_nodes.schedule.track import SPEED_TOLERANCE_RPM
from rig_nodes.schedule.units import rad_s_to_rpm, rpm_to_rad_s
from rig_nodes.validation import fail, number

#: ScheduleState.schedule while a direct command is being followed.
COMMAND = "command"


@dataclass(frozen=True)
class ControllerState:
    """What /rig/schedule_state carries (speeds in r/min)."""

    schedule: str
    state: str
    progress: float
    elapsed_s: float
    lp_setpoint_rpm: float
    hp_setpoint_rpm: float
    message: str


@dataclass(frozen=True)
class Outcome:
    accepted: bool
    message: str
    state: ControllerState


@dataclass(frozen=True)
class LoadedGoal:
    """A schedule read for a goal, or why it could not be (no controller state involved,
    so the node reads and checks a goal without holding up the setpoints)."""

    name: str                       # for ScheduleState.schedule
    what: str                       # how messages name it
    schedule: Schedule | None
    error: str = ""


class SpeedController:
    def __init__(self, limits: SpeedLimits, *, default_rate_rpm_s: float = 100.0,
                 hp_ratio: float = 1.5, schedules_dir: str | Path = SCHEDULES_DIR,
                 initial_rpm: tuple[float, float] = (0.0, 0.0)):
        self.limits = limits
        self.set_default_rate(default_rate_rpm_s)
        self.set_hp_ratio(hp_ratio)
        self.schedules_dir = Path(schedules_dir)
        self._rpm = (float(initial_rpm[0]), float(initial_rpm[1]))
        self._run: ScheduleRunner | None = None
        self._tag = ""                    # the command or schedule the state refers to
        self._rejected: tuple[str, str] | None = None   # (name, message) while idle
        self._message = "idle: no command yet"

    # --- settings (the node's live parameters) --------------------------------------
    def set_default_rate(self, rate_rpm_s: float) -> None:
        """The LP rate of commands without one; within the LP limits (RigError if not)."""
        lp = self.limits.lp
        self.default_rate_rpm_s = number(
            "default_rate_rpm_s", rate_rpm_s, low=max(lp.min_band_rate_rpm_s, 0.0),
            low_open=lp.min_band_rate_rpm_s == 0.0, high=lp.max_acceleration_rpm_s,
            unit="r/min/s; between lp min_band_rate_rpm_s and max_acceleration_rpm_s")

    def set_hp_ratio(self, ratio: float) -> None:
        """The HP/LP ratio of a command that gives only LP."""
        self.hp_ratio = hp_ratio_value(ratio)

    # --- clock --------------------------------------------------------------------
    def update(self, now: float) -> tuple[float, float]:
        """Advance to clock time `now` (s); returns the (LP, HP) setpoint in rad/s."""
        if self._run is not None:
            was = self._run.state
            lp, hp = self._run.update(now)
            self._rpm = (rad_s_to_rpm(lp), rad_s_to_rpm(hp))
            if was == RUNNING and self._run.state == DONE:
                self._message = self._done_message()
            return lp, hp
        return rpm_to_rad_s(self._rpm[0]), rpm_to_rad_s(self._rpm[1])

    @property
    def setpoint_rpm(self) -> tuple[float, float]:
        return self._rpm

    @property
    def run(self) -> ScheduleRunner | None:
        """The current (or last) run; the action server watches its identity."""
        return self._run

    def state(self) -> ControllerState:
        lp, hp = self._rpm
        if self._rejected is not None and not (self._run and self._run.active):
            name, message = self._rejected
            return ControllerState(name, REJECTED, 0.0, 0.0, lp, hp, message)
        if self._run is None:
            return ControllerState("", IDLE, 0.0, 0.0, lp, hp, self._message)
        r = self._run
        return ControllerState(r.schedule.name, r.state, r.progress, r.elapsed_s, lp, hp,
                               self._message)

    def describe_segment(self) -> str:
        r = self._run
        return r.schedule.describe_at(r.elapsed_s) if r else ""

    # --- requests -----------------------------------------------------------------
    def command(self, data: Sequence[float], now: float) -> Outcome:
        """A direct command (see rig_nodes.schedule.command for the layout)."""
        tag = command_tag(data)
        self.update(now)
        try:
            self._refuse_if_schedule_active(f"{tag}")
            cmd = parse_command(data)
            target = cmd.targets(self.hp_ratio)
            rate = cmd.rate_rpm_s if cmd.rate_rpm_s is not None else self.default_rate_rpm_s
            move = linear_move(COMMAND, self._rpm, target, rate)
            check_schedule(move, self.limits, what="")
            # The move's check sees no rate when there is nothing to ramp (already at the
            # target): an absurd rate is refused then too, never silently accepted.
            limit = self.limits.lp.max_acceleration_rpm_s
            if rate > limit:
                raise fail("data[2] (rate)", rate, f"must be <= {limit:g} r/min/s (speed "
                                                   "limit lp.max_acceleration_rpm_s)")
        except RigError as exc:
            return self._reject(COMMAND, f"{tag}: rejected: {exc}")
        self._start(move, now, tag, f"{tag}: accepted, ramping to LP {target[0]:g} r/min, "
                                    f"HP {target[1]:g} r/min in {move.duration:g} s")
        return self._accept()

    def run_named(self, name: str, now: float) -> Outcome:
        """A schedule from the schedules directory, by plain name (never a path)."""
        return self.start(self.load_named(name), now)

    def run_yaml(self, text: str, now: float) -> Outcome:
        return self.start(self.load_yaml(text), now)

    def load_named(self, name: str) -> LoadedGoal:
        return _load(lambda: load_schedule_file(resolve_schedule_path(name, self.schedules_dir)),
                     _state_name(name), f"schedule {clip(name)!r}")

    def load_yaml(self, text: str) -> LoadedGoal:
        return _load(lambda: parse_schedule(text), "", "inline schedule")

    def start(self, goal: LoadedGoal, now: float) -> Outcome:
        """Run a loaded goal (see run_schedule), or reject it with the reason."""
        if goal.schedule is None:
            self.update(now)
            return self._reject(goal.name, f"{goal.what}: rejected: {goal.error}")
        return self.run_schedule(goal.schedule, now)

    def run_schedule(self, schedule: Schedule, now: float) -> Outcome:
        """Start `schedule`; if the setpoint is elsewhere, first ramp to its start
        (LP at the default rate, HP in step)."""
        what = schedule.label
        self.update(now)
        try:
            self._refuse_if_schedule_active(what)
            check_schedule(schedule, self.limits, what="")   # times as in the file
            plan, note = schedule, ""
            start = schedule.start_rpm
            if any(abs(a - b) > SPEED_TOLERANCE_RPM for a, b in zip(start, self._rpm)):
                approach = linear_move(schedule.name, self._rpm, start, self.default_rate_rpm_s,
                                       where="approach")
                check_schedule(approach, self.limits, what="", final_hold=False)
                plan = approach.then(schedule)
                note = (f" after a {approach.duration:g} s approach to LP {start[0]:g}, "
                        f"HP {start[1]:g} r/min")
        except RigError as exc:
            return self._reject(schedule.name, f"{what}: rejected: {exc}")
        self._start(plan, now, what, f"{what}: started, {plan.duration:g} s{note}")
        return self._accept()

    def pause(self, now: float) -> Outcome:
        self.update(now)
        r = self._run
        if r is None or r.state != RUNNING:
            return self._reject(self._name(), f"pause rejected: nothing is running "
                                              f"(state {self.state().state})")
        for shaft, rpm in zip(("lp", "hp"), self._rpm):
            band = self.limits.rotor(shaft).band_containing(rpm)
            if band:
                return self._reject_event(
                    f"pause rejected: {shaft} setpoint {rpm:g} r/min is inside forbidden band "
                    f"[{band[0]:g}, {band[1]:g}] r/min; the rig must not dwell there")
        r.pause(now)
        self._message = f"{self._tag}: paused at {r.elapsed_s:g} s{self._speeds_text()}"
        return self._accept()

    def resume(self, now: float) -> Outcome:
        self.update(now)
        r = self._run
        if r is None or r.state != PAUSED:
            return self._reject(self._name(), f"resume rejected: nothing is paused "
                                              f"(state {self.state().state})")
        r.resume(now)
        self._message = f"{self._tag}: resumed at {r.elapsed_s:g} s"
        return self._accept()

    def abort(self, now: float, why: str = "abort requested") -> Outcome:
        """Stop the run; setpoints hold where they are (always accepted if active)."""
        self.update(now)
        r = self._run
        if r is None or not r.active:
            return self._reject(self._name(), f"abort rejected: nothing is running or paused "
                                              f"(state {self.state().state})")
        r.abort(now)
        warn = ""
        for shaft, rpm in zip(("lp", "hp"), self._rpm):
            band = self.limits.rotor(shaft).band_containing(rpm)
            if band:
                warn += (f"; WARNING: {shaft} holds inside forbidden band [{band[0]:g}, "
                         f"{band[1]:g}] r/min, command a speed outside it")
        self._message = (f"{self._tag}: aborted ({why}) at {r.elapsed_s:g} s of "
                         f"{r.schedule.duration:g} s, holding{self._speeds_text()}{warn}")
        return self._accept()

    # --- helpers ------------------------------------------------------------------
    def _refuse_if_schedule_active(self, what: str) -> None:
        r = self._run
        if r is not None and r.active and r.schedule.name != COMMAND:
            raise RigError(f"{r.schedule.label} is {r.state}; abort it first "
                           "(/rig/schedule/abort)")

    def _start(self, plan: Schedule, now: float, tag: str, message: str) -> None:
        self._rejected = None
        self._tag = tag
        self._message = message
        self._run = ScheduleRunner(plan, now)
        self.update(now)
        if self._run.state == DONE:
            self._message = self._done_message()

    def _done_message(self) -> str:
        if self._run.schedule.name == COMMAND:
            return f"{self._tag}: reached{self._speeds_text()}"
        return f"{self._tag}: done after {self._run.elapsed_s:g} s{self._speeds_text()}"

    def _speeds_text(self) -> str:
        return f" LP {self._rpm[0]:.6g} r/min, HP {self._rpm[1]:.6g} r/min"

    def _name(self) -> str:
        return self._run.schedule.name if self._run else ""

    def _accept(self) -> Outcome:
        return Outcome(True, self._message, self.state())

    def _reject(self, name: str, message: str) -> Outcome:
        """Record a rejection; while a run is active its state stays, the event is
        still returned for publishing."""
        message = bounded(message)
        if self._run is not None and self._run.active:
            return self._reject_event(message, name)
        self._rejected = (name, message)
        return Outcome(False, message, self.state())

    def _reject_event(self, message: str, name: str | None = None) -> Outcome:
        now = self.state()
        event = ControllerState(name if name is not None else now.schedule, REJECTED,
                                now.progress, now.elapsed_s, now.lp_setpoint_rpm,
                                now.hp_setpoint_rpm, message)
        return Outcome(False, message, event)


def _state_name(name) -> str:
    """What ScheduleState.schedule shows for a requested name: the name, or an excerpt."""
    if isinstance(name, str) and len(name) <= MAX_NAME_CHARS:
        return name
    return excerpt(name, MAX_NAME_CHARS)


def _load(load, name: str, what: str) -> LoadedGoal:
    try:
        return LoadedGoal(name, what, load())
    except RigError as exc:
        return LoadedGoal(name, what, None, str(exc))
