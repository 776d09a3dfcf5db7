"""Speed limits of the rig's drives and the check of a schedule against them.

Per shaft: a maximum speed, a maximum acceleration, and forbidden bands
(around critical speeds) in which the rig must not dwell: a ramp may cross a
band at no less than `min_band_rate_rpm_s`; holds, slow ramps and a final
(held) speed inside a band are rejected.  Bands are closed intervals.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from rig_nodes.errors import ConfigError
from rig_nodes.paths import CONFIG_DIR
from rig_nodes.schedule.fields import check_keys, fail, items, non_negative, number, positive
from rig_nodes.schedule.schedule import Schedule
from rig_nodes.schedule.text import read_schedule_file, schedule_data
from rig_nodes.schedule.track import Track

DEFAULT_LIMITS_FILE = CONFIG_DIR / "speed_limits.yaml"

#: Relative slack for limit comparisons: rates computed from durations can be
#: off by an ulp (300 r/min/s may come out as 300.00000000000006).
_REL = 1e-9

_ROTOR_KEYS = ("max_speed_rpm", "max_acceleration_rpm_s", "forbidden_bands_rpm",
               "min_band_rate_rpm_s")


@dataclass(frozen=True)
class RotorLimits:
    max_speed_rpm: float
    max_acceleration_rpm_s: float
    forbidden_bands_rpm: tuple[tuple[float, float], ...] = ()
    min_band_rate_rpm_s: float = 0.0

    def band_containing(self, rpm: float) -> tuple[float, float] | None:
        for lo, hi in self.forbidden_bands_rpm:
            if lo <= rpm <= hi:
                return lo, hi
        return None


@dataclass(frozen=True)
class SpeedLimits:
    lp: RotorLimits
    hp: RotorLimits
    source: str = "speed_limits"

    def rotor(self, shaft: str) -> RotorLimits:
        return self.lp if shaft == "lp" else self.hp


def rotor_limits_from_mapping(where: str, data) -> RotorLimits:
    check_keys(where, data, _ROTOR_KEYS[:2], _ROTOR_KEYS[2:])
    max_speed = positive(f"{where}.max_speed_rpm", data["max_speed_rpm"], "r/min")
    max_acc = positive(f"{where}.max_acceleration_rpm_s", data["max_acceleration_rpm_s"],
                       "r/min/s")
    min_rate = number(f"{where}.min_band_rate_rpm_s", data.get("min_band_rate_rpm_s", 0.0),
                      low=0.0, high=max_acc, unit="r/min/s; a band must be crossable within "
                      "max_acceleration_rpm_s")
    raw_bands = data.get("forbidden_bands_rpm", []) or []
    if raw_bands:
        items(f"{where}.forbidden_bands_rpm", raw_bands, "of [lo, hi] (r/min)")
    bands = []
    for i, band in enumerate(raw_bands):
        at = f"{where}.forbidden_bands_rpm[{i}]"
        if not isinstance(band, list) or len(band) != 2:
            raise fail(at, band, "must be a pair [lo, hi] (r/min)")
        lo = non_negative(f"{at}[0]", band[0], "r/min")
        hi = number(f"{at}[1]", band[1], low=lo, low_open=True, high=max_speed,
                    unit="r/min; above lo and not above max_speed_rpm")
        bands.append((lo, hi))
    return RotorLimits(max_speed, max_acc, tuple(sorted(bands)), min_rate)


def limits_from_mapping(data, source: str = "speed_limits") -> SpeedLimits:
    check_keys("", data, ("lp", "hp"))
    return SpeedLimits(rotor_limits_from_mapping("lp", data["lp"]),
                       rotor_limits_from_mapping("hp", data["hp"]), source)


def load_limits(path: str | Path | None = None) -> SpeedLimits:
    """Read `config/speed_limits.yaml` (or `path`); errors name file and field.

    Read like a schedule (bounded, never quoting a file that is not one back).
    """
    path = Path(path) if path else DEFAULT_LIMITS_FILE
    noun = "a speed limits file"
    data = schedule_data(read_schedule_file(path, "speed limits file", noun),
                         f"speed limits file {str(path)!r}", noun)
    try:
        return limits_from_mapping(data, str(path))
    except ConfigError as exc:
        raise ConfigError(f"speed limits file {str(path)!r}: {exc}") from None


def check_schedule(schedule: Schedule, limits: SpeedLimits, what: str | None = None,
                   final_hold: bool = True) -> None:
    """Raise ConfigError naming segment, value and limit if `schedule` breaks `limits`.

    Messages start with `what` (default ``schedule '<name>'``; "" for none).
    `final_hold=False` for a part that another schedule continues (its end
    speed is not held).
    """
    what = f"{schedule.label}: " if what is None else (f"{what}: " if what else "")
    for shaft, track in (("lp", schedule.lp), ("hp", schedule.hp)):
        _check_track(what, shaft, track, limits.rotor(shaft), final_hold)


def _magnitudes(what: str, shaft: str, track: Track) -> Track:
    """A counter-rotating HP track (every speed <= 0) as its speed magnitudes: the
    limits bound how fast the spool turns, in either sense (docs/conventions.md)."""
    if shaft != "hp" or min(track.rpm) >= 0.0:
        return track
    if max(track.rpm) > 0.0:
        raise ConfigError(f"{what}hp speed changes sign ({min(track.rpm):g} .. "
                          f"{max(track.rpm):g} r/min): the HP spool turns one way, all >= 0 "
                          f"(co-rotating) or all <= 0 (counter-rotating)")
    return Track(track.times, [-n for n in track.rpm], track.piece_segment, track.segments)


def _check_track(what: str, shaft: str, track: Track, lim: RotorLimits,
                 final_hold: bool) -> None:
    field = f"speed limit {shaft}"
    track = _magnitudes(what, shaft, track)
    for t0, t1, n0, n1, seg in track.pieces():
        at = f"{what}{seg}, t = {t0:g}..{t1:g} s"
        top = max(n0, n1)
        if min(n0, n1) < 0.0:
            raise ConfigError(f"{at}: {shaft} speed {min(n0, n1):g} r/min is negative")
        if top > lim.max_speed_rpm * (1 + _REL):
            raise ConfigError(f"{at}: {shaft} speed {top:g} r/min exceeds "
                              f"{field}.max_speed_rpm = {lim.max_speed_rpm:g} r/min")
        rate = abs(n1 - n0) / (t1 - t0)
        if rate > lim.max_acceleration_rpm_s * (1 + _REL):
            raise ConfigError(f"{at}: {shaft} rate {rate:g} r/min/s exceeds "
                              f"{field}.max_acceleration_rpm_s = "
                              f"{lim.max_acceleration_rpm_s:g} r/min/s")
        for lo, hi in lim.forbidden_bands_rpm:
            if rate == 0.0:
                inside = lo <= n0 <= hi
            else:
                inside = top > lo and min(n0, n1) < hi
            if inside and rate < lim.min_band_rate_rpm_s * (1 - _REL):
                if rate == 0.0:
                    problem = f"dwells at {n0:g} r/min"
                else:
                    problem = f"crosses at {rate:g} r/min/s"
                raise ConfigError(
                    f"{at}: {shaft} {problem} inside forbidden band [{lo:g}, {hi:g}] r/min "
                    f"({field}.forbidden_bands_rpm); holds must lie outside the band and ramps "
                    f"must cross it at >= {lim.min_band_rate_rpm_s:g} r/min/s")
    end = track.end_rpm
    if not final_hold:
        return
    if end > lim.max_speed_rpm * (1 + _REL):
        raise ConfigError(f"{what}{shaft} speed {end:g} r/min exceeds "
                          f"{field}.max_speed_rpm = {lim.max_speed_rpm:g} r/min")
    band = lim.band_containing(end)
    if band:
        raise ConfigError(
            f"{what}{shaft} ends at {end:g} r/min inside forbidden band "
            f"[{band[0]:g}, {band[1]:g}] r/min ({field}.forbidden_bands_rpm); the final speed "
            f"is held, so it must lie outside every band")
