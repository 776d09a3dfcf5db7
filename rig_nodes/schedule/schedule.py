"""A speed schedule for both shafts: a pure function of schedule time."""

from __future__ import annotations

from rig_nodes.errors import RigError
from rig_nodes.schedule.coupling import IndependentHp
from rig_nodes.schedule.track import SPEED_TOLERANCE_RPM, Segment, Track, TrackBuilder
from rig_nodes.schedule.units import rad_s_to_rpm


class Schedule:
    """LP track plus an HP rule; `setpoint(t)` is (lp, hp) in rad/s.

    The shorter of the two tracks (independent HP) holds its final speed until
    the longer one ends; after `duration` both hold their final speeds.
    """

    def __init__(self, name: str, lp: Track, hp_rule, description: str = "",
                 faults: tuple = ()):
        self.name = name
        self.description = description
        self.faults = tuple(faults)       # FaultSpec: the `faults:` list of the file
        self.hp_rule = hp_rule
        hp = hp_rule.compile(lp)
        total = max(lp.duration, hp.duration)
        self.lp = lp.extended_to(total, "lp")
        self.hp = hp.extended_to(total, "hp")
        if isinstance(hp_rule, IndependentHp):
            self.hp_rule = IndependentHp(self.hp)

    @property
    def duration(self) -> float:
        return self.lp.duration

    @property
    def label(self) -> str:
        """How messages name it: ``schedule 'runup'`` or ``inline schedule``."""
        return f"schedule {self.name!r}" if self.name else "inline schedule"

    def setpoint(self, t: float) -> tuple[float, float]:
        """(LP, HP) setpoint at schedule time t, rad/s."""
        lp = self.lp.at(t)
        return lp, self.hp_rule.hp_at(t, lp)

    def setpoint_rpm(self, t: float) -> tuple[float, float]:
        lp, hp = self.setpoint(t)
        return rad_s_to_rpm(lp), rad_s_to_rpm(hp)

    @property
    def start_rpm(self) -> tuple[float, float]:
        return self.lp.start_rpm, self.hp.start_rpm

    @property
    def end_rpm(self) -> tuple[float, float]:
        return self.lp.end_rpm, self.hp.end_rpm

    def segment_at(self, t: float) -> tuple[Segment, Segment]:
        """The (LP, HP) segments active at schedule time t."""
        return self.lp.segment_at(t), self.hp.segment_at(t)

    def describe_at(self, t: float) -> str:
        lp, hp = self.segment_at(t)
        if isinstance(self.hp_rule, IndependentHp):
            return f"{lp}; {hp}"
        return f"{lp}; {self.hp_rule.describe()}"

    def then(self, other: Schedule, name: str | None = None) -> Schedule:
        """This schedule followed by `other`, which must start where this one ends."""
        return Schedule(name or other.name, self.lp.then(other.lp),
                        IndependentHp(self.hp.then(other.hp)),
                        other.description)

    def __repr__(self) -> str:
        return f"Schedule({self.name!r}, {self.duration:g} s, {self.hp_rule.describe()})"


def linear_move(name: str, start_rpm: tuple[float, float], target_rpm: tuple[float, float],
                rate_rpm_s: float, where: str = "command") -> Schedule:
    """Both shafts ramp from `start_rpm` to `target_rpm`, arriving together.

    The rate applies to LP; HP moves in step (its rate scales with its change).
    If LP does not change, the rate applies to HP.  Between two points with the
    same HP/LP ratio, the ratio therefore holds all along the move.
    """
    if not rate_rpm_s > 0.0:
        raise RigError(f"{where} rate = {rate_rpm_s!r}: must be > 0 (r/min/s)")
    (lp0, hp0), (lp1, hp1) = start_rpm, target_rpm
    d_lp, d_hp = lp1 - lp0, hp1 - hp0
    if abs(d_lp) > SPEED_TOLERANCE_RPM:
        duration = abs(d_lp) / rate_rpm_s
    elif abs(d_hp) > SPEED_TOLERANCE_RPM:
        duration = abs(d_hp) / rate_rpm_s
    else:
        duration = 0.0
    tracks = []
    for shaft, n0, n1 in (("lp", lp0, lp1), ("hp", hp0, hp1)):
        b = TrackBuilder(n0)
        if duration > 0.0:
            rate = abs(n1 - n0) / duration
            seg = b.segment(f"{where} {shaft}", "ramp",
                            f"ramp {n0:g} -> {n1:g} r/min at {rate:g} r/min/s")
            b.line_to(duration, n1, seg)
        else:
            b.segment(f"{where} {shaft}", "steady", f"steady {n1:g} r/min")
        tracks.append(b.build(f"{where} {shaft}"))
    return Schedule(name, tracks[0], IndependentHp(tracks[1]))
