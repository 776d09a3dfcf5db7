"""How the HP setpoint follows from the schedule: its own track, a ratio to LP,
or a table HP(LP).

Each rule evaluates HP exactly from the LP value at run time (so a ratio lock
holds to rounding) and also compiles an HP track of linear pieces, which the
limit checks and concatenation work on.
"""

from __future__ import annotations

import bisect

from rig_nodes.errors import ConfigError
from rig_nodes.schedule.bounds import MAX_PIECES
from rig_nodes.schedule.track import Segment, Track
from rig_nodes.units import RAD_S_PER_RPM


def _follow(lp: Track, how: str) -> list[Segment]:
    """HP segments mirroring LP's, so an HP limit error names the LP segment."""
    return [Segment("hp", s.kind, f"{how}, {s.where}: {s.detail}", s.start, s.end)
            for s in lp.segments]


class IndependentHp:
    """HP runs its own track (``hp.segments`` in a file)."""

    kind = "independent"

    def __init__(self, track: Track):
        self.track = track

    def hp_at(self, t: float, lp_rad_s: float) -> float:
        return self.track.at(t)

    def compile(self, lp: Track, where: str = "hp") -> Track:
        return self.track

    def describe(self) -> str:
        return "hp independent"


class RatioLock:
    """HP = ratio x LP at every instant (a geared or speed-matched rig)."""

    kind = "ratio"

    def __init__(self, ratio: float):
        self.ratio = float(ratio)

    def hp_at(self, t: float, lp_rad_s: float) -> float:
        return self.ratio * lp_rad_s

    def compile(self, lp: Track, where: str = "hp") -> Track:
        segs = _follow(lp, f"= {self.ratio:g} x lp")
        return Track(lp.times, [self.ratio * n for n in lp.rpm], lp.piece_segment, segs)

    def describe(self) -> str:
        return f"hp = {self.ratio:g} x lp"


class TableLock:
    """HP = table(LP), linear between the table's points (LP strictly increasing)."""

    kind = "table"

    def __init__(self, lp_rpm, hp_rpm):
        self.lp_rpm = tuple(float(v) for v in lp_rpm)
        self.hp_rpm = tuple(float(v) for v in hp_rpm)
        self._lp = tuple(v * RAD_S_PER_RPM for v in self.lp_rpm)
        self._hp = tuple(v * RAD_S_PER_RPM for v in self.hp_rpm)

    @staticmethod
    def _interp(x: float, xs, ys) -> float:
        if x <= xs[0]:
            return ys[0]
        if x >= xs[-1]:
            return ys[-1]
        k = bisect.bisect_right(xs, x) - 1
        return ys[k] + (ys[k + 1] - ys[k]) * ((x - xs[k]) / (xs[k + 1] - xs[k]))

    def hp_rpm_of(self, lp_rpm: float) -> float:
        return self._interp(lp_rpm, self.lp_rpm, self.hp_rpm)

    def hp_at(self, t: float, lp_rad_s: float) -> float:
        return self._interp(lp_rad_s, self._lp, self._hp)

    def compile(self, lp: Track, where: str = "hp") -> Track:
        """HP track with extra knots where LP crosses a table point (exactly linear there)."""
        lo, hi = self.lp_rpm[0], self.lp_rpm[-1]
        for t, n in zip(lp.times, lp.rpm):
            if n < lo or n > hi:
                raise ConfigError(
                    f"{where}.table covers LP {lo:g}..{hi:g} r/min, but the LP schedule reaches "
                    f"{n:g} r/min at t = {t:g} s: extend the table to cover every LP speed")
        times, rpm, pieces = [lp.times[0]], [self.hp_rpm_of(lp.rpm[0])], []
        for k in range(len(lp.times) - 1):
            t0, t1, n0, n1 = lp.times[k], lp.times[k + 1], lp.rpm[k], lp.rpm[k + 1]
            # table points strictly between n0 and n1 (the table is sorted)
            inner = list(self.lp_rpm[bisect.bisect_right(self.lp_rpm, min(n0, n1)):
                                     bisect.bisect_left(self.lp_rpm, max(n0, n1))])
            if len(pieces) + len(inner) + 1 > MAX_PIECES:
                # each LP piece can cross many table points: bounded like any track
                raise ConfigError(f"{where}.table: the HP track would have more than "
                                  f"{MAX_PIECES} linear pieces (every LP piece gets one per "
                                  f"table point it crosses); at most {MAX_PIECES}")
            inner.sort(reverse=n1 < n0)
            for x in inner:
                times.append(t0 + (x - n0) / (n1 - n0) * (t1 - t0))
                rpm.append(self.hp_rpm_of(x))
                pieces.append(lp.piece_segment[k])
            times.append(t1)
            rpm.append(self.hp_rpm_of(n1))
            pieces.append(lp.piece_segment[k])
        segs = _follow(lp, "= table(lp)")
        return Track(times, rpm, pieces, segs)

    def describe(self) -> str:
        return f"hp = table(lp), {len(self.lp_rpm)} points"
