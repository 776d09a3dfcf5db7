"""One shaft's speed as a piecewise-linear function of schedule time.

Every schedule kind (hold, ramp, dwell steps, table, sequences of them) is a
chain of linear pieces, so one representation serves evaluation, limit checks
and concatenation.  Knots are kept both in r/min (the file's numbers, so limit
checks compare the user's values without a round trip through rad/s) and in
rad/s (what is published).
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass

from rig_nodes.errors import ConfigError, RigError
from rig_nodes.schedule.bounds import MAX_DURATION_S, MAX_PIECES
from rig_nodes.units import RAD_S_PER_RPM

#: Two speeds closer than this (r/min) count as equal when checking continuity.
SPEED_TOLERANCE_RPM = 1e-6


@dataclass(frozen=True)
class Segment:
    """A span of schedule time produced by one entry of a schedule file.

    `where` is the entry's path in the file (``lp.segments[2]``), `kind` its
    type, `detail` a short human description (``ramp 300 -> 6000 r/min``).
    """

    where: str
    kind: str
    detail: str
    start: float
    end: float

    def __str__(self) -> str:
        return f"{self.where} ({self.detail})"


class Track:
    """Knots (t_k, n_k) with t strictly increasing from 0; linear in between.

    Before t = 0 the first speed applies, after the last knot the last speed
    (a finished schedule holds its final value).
    """

    __slots__ = ("times", "rpm", "rad_s", "piece_segment", "segments")

    def __init__(self, times, rpm, piece_segment, segments):
        times, rpm = tuple(float(t) for t in times), tuple(float(n) for n in rpm)
        if not times or len(times) != len(rpm) or times[0] != 0.0:
            raise ValueError("a track needs matching knots starting at t = 0")
        if any(b <= a for a, b in zip(times, times[1:])):
            raise ValueError("track knot times must increase strictly")
        if len(piece_segment) != len(times) - 1 or not segments:
            raise ValueError("every piece of a track needs a segment")
        self.times = times
        self.rpm = rpm
        self.rad_s = tuple(n * RAD_S_PER_RPM for n in rpm)
        self.piece_segment = tuple(piece_segment)
        self.segments = tuple(segments)

    @property
    def duration(self) -> float:
        return self.times[-1]

    @property
    def start_rpm(self) -> float:
        return self.rpm[0]

    @property
    def end_rpm(self) -> float:
        return self.rpm[-1]

    def _piece(self, t: float) -> int:
        """Index k of the piece [t_k, t_k+1) containing t (clamped to the ends)."""
        k = bisect.bisect_right(self.times, t) - 1
        return min(max(k, 0), len(self.times) - 2)

    def at(self, t: float) -> float:
        """Speed at schedule time t, rad/s."""
        return self._value(t, self.rad_s)

    def at_rpm(self, t: float) -> float:
        return self._value(t, self.rpm)

    def _value(self, t: float, values) -> float:
        if t <= 0.0 or len(values) == 1:
            return values[0]
        if t >= self.times[-1]:
            return values[-1]
        k = self._piece(t)
        t0, t1 = self.times[k], self.times[k + 1]
        return values[k] + (values[k + 1] - values[k]) * ((t - t0) / (t1 - t0))

    def segment_at(self, t: float) -> Segment:
        if len(self.times) == 1:
            return self.segments[0]
        return self.segments[self.piece_segment[self._piece(t)]]

    def pieces(self):
        """Yield (t0, t1, n0, n1, segment) for each linear piece (r/min, s)."""
        for k in range(len(self.times) - 1):
            yield (self.times[k], self.times[k + 1], self.rpm[k], self.rpm[k + 1],
                   self.segments[self.piece_segment[k]])

    def extended_to(self, duration: float, where: str) -> Track:
        """This track followed by a hold of its final speed until `duration`."""
        if duration <= self.duration:
            return self
        hold = Segment(where, "hold", f"holds {self.end_rpm:g} r/min to the end",
                       self.duration, duration)
        return Track(self.times + (duration,), self.rpm + (self.end_rpm,),
                     self.piece_segment + (len(self.segments),), self.segments + (hold,))

    def then(self, other: Track) -> Track:
        """This track followed by `other` (which must start at this one's end speed)."""
        if abs(other.start_rpm - self.end_rpm) > SPEED_TOLERANCE_RPM:
            raise RigError(f"cannot join tracks: {other.start_rpm:g} r/min does not continue "
                           f"from {self.end_rpm:g} r/min")
        shift = self.duration
        segs = self.segments + tuple(
            Segment(s.where, s.kind, s.detail, s.start + shift, s.end + shift)
            for s in other.segments)
        if len(other.times) == 1:
            return Track(self.times, self.rpm, self.piece_segment, segs)
        base = len(self.segments)
        return Track(self.times + tuple(t + shift for t in other.times[1:]),
                     self.rpm + other.rpm[1:],
                     self.piece_segment + tuple(base + i for i in other.piece_segment),
                     segs)

    def __repr__(self) -> str:
        return f"Track({len(self.times)} knots, {self.duration:g} s)"


class TrackBuilder:
    """Accumulates knots while a schedule file is read, in r/min and seconds.

    Durations are computed from the file's own numbers (e.g. 5700 r/min at
    100 r/min/s is exactly 57 s), so ramp end times are exact.  It stops a
    schedule that expands past the bounds (a `sequence` repeated inside a
    repeated `sequence`...) as soon as it gets there, so expansion costs at
    most MAX_PIECES steps.
    """

    def __init__(self, start_rpm: float | None):
        self.t = 0.0
        self.rpm = start_rpm
        self.entries = 0
        self._times: list[float] = [0.0]
        self._rpm: list[float | None] = [start_rpm]
        self._pieces: list[int] = []
        self._segments: list[Segment] = []

    def begin(self, start_rpm: float) -> None:
        """Fix the start speed if the first segment is what defines it."""
        self.rpm = start_rpm
        self._rpm[0] = start_rpm

    def segment(self, where: str, kind: str, detail: str) -> int:
        self._segments.append(Segment(where, kind, detail, self.t, self.t))
        return len(self._segments) - 1

    def count_entry(self, where: str) -> None:
        """One more segment entry read, sequences expanded (some add no piece)."""
        self.entries += 1
        if self.entries > MAX_PIECES:
            raise ConfigError(f"{where}: more than {MAX_PIECES} segments once sequences are "
                              f"expanded; at most {MAX_PIECES}")

    def line_to(self, duration: float, rpm: float, seg: int) -> None:
        """Linear piece of `duration` seconds ending at `rpm`."""
        where, detail = self._segments[seg].where, self._segments[seg].detail
        if len(self._pieces) >= MAX_PIECES:
            raise ConfigError(f"{where}: more than {MAX_PIECES} linear pieces once sequences "
                              f"are expanded; at most {MAX_PIECES}")
        if self.t + duration > MAX_DURATION_S:
            # The segment's own words (its speeds, rate or duration) say what to change.
            raise ConfigError(f"{where} ({detail}): the schedule would run past "
                              f"{self.t + duration:g} s; a schedule lasts at most "
                              f"{MAX_DURATION_S:g} s ({MAX_DURATION_S / 3600:g} h)")
        self.t += duration
        self.rpm = rpm
        self._times.append(self.t)
        self._rpm.append(rpm)
        self._pieces.append(seg)
        s = self._segments[seg]
        self._segments[seg] = Segment(s.where, s.kind, s.detail, s.start, self.t)

    def build(self, where: str) -> Track:
        if self._rpm[0] is None:
            raise RigError(f"{where}: no start speed")
        if not self._segments:
            self._segments.append(Segment(where, "steady", f"steady {self._rpm[0]:g} r/min",
                                          0.0, 0.0))
        return Track(self._times, self._rpm, self._pieces, self._segments)
