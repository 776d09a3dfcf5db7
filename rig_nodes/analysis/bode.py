"""Bode/polar data, critical speeds, API 684 amplification factor and separation margin.

Critical speeds are read off a 1x order's Bode data the way a test engineer
does it on an ADRE plot:

1. candidate peaks are local maxima of the 0-pk amplitude whose prominence is
   at least ``(1 - 1/sqrt 2)`` of the peak, i.e. the curve falls to the
   half-power level on both sides before rising higher;
2. the half-power points N1, N2 (amplitude = peak / sqrt 2, interpolated) give
   the API 684 amplification factor ``AF = Nc / (N2 - N1)``;
3. the phase lag must change by at least `min_phase_change_deg` (default 45)
   between N1 and N2: a single-DOF resonance turns by 90 deg there (45 -> 135
   deg), a mode with runout or a neighbouring mode by less; a peak with less
   phase change is not a resonance (beat, rub, structural peak) and is
   rejected (or returned with ``is_resonance=False``);
4. the peak speed is refined by a least-squares parabola through the samples
   above 0.97 x peak (the peak is asymmetric: a 0.9 band biases the vertex by
   0.2 % at zeta = 0.1, 0.97 by 0.06 %); ``rpm_phase`` is where the phase
   passes midway between its half-power values (the undamped natural frequency for one DOF, while
   the amplitude peak sits at ``wn / sqrt(1 - 2 zeta^2)``).

Peaks inside flagged windows are reported with the OR of the flags there.

A peak is only a critical speed if the sweep made it (`REJECTIONS` names the
reasons; `find_critical_speeds(..., include_rejected=True)` returns the
rejected peaks with their `reasons`):

* ``noise``: the peak estimate is LOW_SNR: its phase, hence its half-power
  points and phase turn, are noise (e.g. 1xLP at 300 r/min: 0.006 um);
* ``data edge``: the half-power level is not reached inside the data, or the
  band holds estimates flagged SETTLING or DROPPED_INPUT (start or end of the
  data, a gap, a standstill): the smoother lacks data on one side, and a cut
  bag ends in such a window;
* ``not swept``: somewhere between the half-power points the speed does not
  move in the peak's direction at `MIN_SWEEP_RATE_RPM_S` or more: the
  amplitude changed at (nearly) constant speed -- a dwell, a start transient
  decaying, the drive settling onto a hold speed;
* ``sweep edge``: the ramp through the peak does not go on for at least half
  the half-power band beyond each half-power point: the fall may be the end
  of the ramp (the response settling at the hold speed), not the resonance;
* ``absurd AF``: AF above `MAX_PLAUSIBLE_AF` (50: a damping ratio below 1 %,
  less than a rotor on its bearings has; a dwell or the end of a ramp gives
  AFs of hundreds to thousands);
* ``no phase turn``: less than `min_phase_change_deg` between N1 and N2.

Separation margin (API RP 684, Standard Paragraph SP6.8.2.10; the same rule is
API 617 7th ed. 2.6.2.10 / 8th ed. 4.8.2.10 / 9th ed. 6.8.2.10; cross-checked
against the `api_report` module of the ROSS rotordynamics package):
  * AF < 2.5: critically damped, no separation margin required;
  * critical below the minimum operating speed:
    SM = min(16, 17 (1 - 1 / (AF - 1.5))) percent of the minimum speed;
  * critical above the maximum continuous speed:
    SM = min(26, 10 + 17 (1 - 1 / (AF - 1.5))) percent of the MCS.
The actual margin is expressed the same way: (N_min - Nc) / N_min below,
(Nc - N_mcs) / N_mcs above; a critical inside the range has a negative margin
to the nearer end.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from rig_nodes.analysis import inputs
from rig_nodes.analysis.orders import Order
from rig_nodes.analysis.quality import Quality, flag_names
from rig_nodes.analysis.result import AmplitudeViews, OrderTrackResult
from rig_nodes.errors import RigError

HALF_POWER = 1.0 / math.sqrt(2.0)
AF_CRITICALLY_DAMPED = 2.5
DEFAULT_MIN_PHASE_CHANGE_DEG = 45.0
PEAK_FIT_LEVEL = 0.97     # parabola fit band: asymmetry bias < 0.06 % for zeta <= 0.1
MAX_PLAUSIBLE_AF = 50.0   # zeta < 1 %: not a rotor on its bearings
MIN_SWEEP_RATE_RPM_S = 1.0  # slower is a dwell (schedules ramp at tens of r/min/s)
SWEEP_EDGE_BANDS = 0.5    # the ramp must go on this many half-power bands beyond N1, N2
REJECTIONS = {
    "noise": "amplitude at the noise floor (LOW_SNR at the peak)",
    "data edge": "at the edge of the data (half-power band not inside the settled data)",
    "not swept": f"not swept (speed ramping slower than {MIN_SWEEP_RATE_RPM_S:g} r/min/s "
                 "somewhere in the half-power band)",
    "sweep edge": "at the edge of the swept range (the ramp ends within half a half-power "
                  "band of it)",
    "absurd AF": f"amplification factor above {MAX_PLAUSIBLE_AF:g}",
    "no phase turn": "phase lag turns too little between the half-power points",
}


# -- API 684 separation margin ------------------------------------------------------------
def required_separation_margin_pct(amplification_factor: float, side: str) -> float:
    """Required separation margin (percent) for a critical with this AF, lying
    'below' the minimum operating speed or 'above' the maximum continuous speed."""
    af = inputs.non_negative("amplification_factor", amplification_factor)
    if side not in ("below", "above"):
        raise RigError(f"side = {side!r}: must be 'below' or 'above' the operating range")
    if af < AF_CRITICALLY_DAMPED:
        return 0.0
    base = 17.0 * (1.0 - 1.0 / (af - 1.5))
    return min(16.0, base) if side == "below" else min(26.0, 10.0 + base)


def separation_margin_pct(rpm: float, operating_range_rpm: Sequence[float]) -> tuple[float, str]:
    """(margin in percent, side) of a critical at `rpm` from (min speed, MCS).

    side is 'below', 'above' or, inside the range, the nearer end ('below' if the
    minimum speed is nearer); inside the range the margin is negative."""
    lo, hi = operating_range(operating_range_rpm)
    n = inputs.positive("rpm", rpm, "r/min")
    if n < lo:
        return 100.0 * (lo - n) / lo, "below"
    if n > hi:
        return 100.0 * (n - hi) / hi, "above"
    to_lo, to_hi = (n - lo) / lo, (hi - n) / hi
    return (-100.0 * to_lo, "below") if to_lo <= to_hi else (-100.0 * to_hi, "above")


#: No shaft of a rig turns faster (the simulator's max_speed_rpm bound is the same).
MAX_SHAFT_RPM = 100000.0


def operating_range(value: Any) -> tuple[float, float]:
    allowed = "must be (minimum operating speed, maximum continuous speed) in r/min, 0 < min <= max"
    try:
        lo, hi = value
    except (TypeError, ValueError):
        raise RigError(f"operating_range_rpm = {value!r}: {allowed}") from None
    lo = inputs.positive("operating_range_rpm[0]", lo, "r/min")
    hi = inputs.positive("operating_range_rpm[1]", hi, "r/min")
    if hi > MAX_SHAFT_RPM:           # a typo, not a shaft (the simulator's own hard limit)
        raise RigError(f"operating_range_rpm[1] = {hi!r}: must be <= {MAX_SHAFT_RPM:g} r/min")
    if lo > hi:
        raise RigError(f"operating_range_rpm = {value!r}: {allowed}")
    return lo, hi


# -- Bode data ------------------------------------------------------------------------------
@dataclass(frozen=True)
class BodeCurve(AmplitudeViews):
    """One order on one probe vs time, with its shaft speed (r/min)."""

    order: Order
    channel: str
    unit: str
    times: np.ndarray
    speed_rpm: np.ndarray
    amplitude: np.ndarray        # complex 0-pk
    quality: np.ndarray

    @property
    def phase_lag_unwrapped_deg(self) -> np.ndarray:
        """Bently phase lag made continuous along the record (starts in [0, 360))."""
        if not len(self.amplitude):
            return np.zeros(0)
        lag = np.degrees(np.unwrap(-np.angle(self.amplitude)))
        return lag - 360.0 * math.floor(lag[0] / 360.0)


def bode_curve(result: OrderTrackResult, order: Any, channel: Any) -> BodeCurve:
    k, c = result.order_index(order), result.channel_index(channel)
    o = result.orders[k]
    return BodeCurve(o, result.channel_names[c], result.unit, result.times,
                     result.speed_rpm[:, k], result.amplitude[:, k, c], result.quality[:, k, c])


def bode_curves(result: OrderTrackResult, orders: Any = None,
                channels: Any = None) -> list[BodeCurve]:
    """Curves for the given orders (default: the 1x orders) and channels (default all)."""
    order_list = _orders_or_1x(result, orders)
    chans = result.channel_names if channels is None else \
        [result.channel_names[result.channel_index(c)] for c in _as_list(channels)]
    return [bode_curve(result, o, c) for o in order_list for c in chans]


def _as_list(v: Any) -> list:
    return [v] if isinstance(v, (str, int, Order)) else list(v)


def _orders_or_1x(result: OrderTrackResult, orders: Any) -> list[Order]:
    if orders is None:
        picked = [o for o in result.orders if o.harmonic == 1]
        return picked or list(result.orders)
    return [result.orders[result.order_index(o)] for o in _as_list(orders)]


# -- critical speeds ------------------------------------------------------------------------
@dataclass(frozen=True)
class CriticalSpeed:
    rpm: float                        # refined amplitude-peak speed
    rpm_phase: float | None           # speed of mid-way phase between half-power points
    order: str                        # "1xLP" / "1xHP"
    probe: str
    unit: str
    time_s: float
    direction: str                    # "run-up" / "coast-down"
    peak_amplitude_0pk: float
    peak_amplitude_pkpk: float
    half_power_rpm: tuple[float, float]
    amplification_factor: float
    phase_change_deg: float           # change of Bently phase lag from N1 to N2
    is_resonance: bool                # passes every test of the module doc
    separation_margin_pct: float | None
    required_margin_pct: float | None
    margin_ok: bool | None
    flags: int
    reasons: tuple[str, ...] = ()     # why it is not a critical speed (REJECTIONS keys)

    @property
    def flag_names(self) -> list[str]:
        return flag_names(self.flags)

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["half_power_rpm"] = list(self.half_power_rpm)
        d["reasons"] = list(self.reasons)
        d[f"peak_amplitude_0pk_{self.unit}"] = d.pop("peak_amplitude_0pk")
        d[f"peak_amplitude_pkpk_{self.unit}"] = d.pop("peak_amplitude_pkpk")
        d["flag_names"] = self.flag_names
        return d


def find_critical_speeds(result: OrderTrackResult, operating_range_rpm: Any = None, *,
                         orders: Any = None, channels: Any = None,
                         min_phase_change_deg: Any = DEFAULT_MIN_PHASE_CHANGE_DEG,
                         include_rejected: bool = False) -> list[CriticalSpeed]:
    """Critical speeds on each (1x order, probe) Bode curve; see the module doc."""
    min_dphi = inputs.number_in("min_phase_change_deg", min_phase_change_deg, 0.0, 180.0,
                                "deg")
    rng = None if operating_range_rpm is None else operating_range(operating_range_rpm)
    found = []
    for curve in bode_curves(result, orders, channels):
        for cs in critical_speeds_of_curve(curve, rng, min_dphi):
            if cs.is_resonance or include_rejected:
                found.append(cs)
    return sorted(found, key=lambda c: (c.time_s, c.order, c.probe))


def peaks_with_prominence(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Local maxima of x and their topographic prominence (as scipy.signal.find_peaks
    with prominence=0 defines them; a plateau counts at its middle sample).

    Written with numpy because scipy.signal takes 0.85 s to import, which every
    `rig run` and `rig analyze` paid for this one function.
    """
    x = np.asarray(x, dtype=float)
    n = len(x)
    if n < 3:
        return np.array([], dtype=int), np.array([])
    # Plateau-aware local maxima: a run of equal values higher than both neighbours.
    change = np.nonzero(np.diff(x))[0] + 1
    starts = np.concatenate([[0], change])
    ends = np.concatenate([change, [n]]) - 1
    values = x[starts]
    is_peak = np.zeros(len(starts), dtype=bool)
    is_peak[1:-1] = (values[1:-1] > values[:-2]) & (values[1:-1] > values[2:])
    peaks = ((starts[is_peak] + ends[is_peak]) // 2).astype(int)
    prominences = np.empty(len(peaks))
    for k, p in enumerate(peaks):
        higher_left = np.nonzero(x[:p] > x[p])[0]
        higher_right = np.nonzero(x[p + 1:] > x[p])[0]
        lo = higher_left[-1] + 1 if len(higher_left) else 0
        hi = p + 1 + higher_right[0] if len(higher_right) else n
        prominences[k] = x[p] - max(x[lo:p + 1].min(), x[p:hi].min())
    return peaks, prominences


def critical_speeds_of_curve(curve: BodeCurve, rng: tuple[float, float] | None,
                             min_phase_change_deg: float) -> list[CriticalSpeed]:
    """Every half-power-prominent peak of the curve, with `reasons` it is not a critical
    speed (empty if it is one)."""
    amp = curve.amplitude_0pk
    if len(amp) < 3:
        return []
    # A counter-rotating HP spool has negative speeds: peaks, half-power band, AF, sweep
    # direction and margins are found on the speed magnitude, and reported signed.
    sign = shaft_sense(curve.speed_rpm)
    rpm = sign * curve.speed_rpm
    lag = curve.phase_lag_unwrapped_deg
    rate = np.gradient(rpm, curve.times)
    peaks, prominences = peaks_with_prominence(amp)
    out = []
    for p, prom in zip(peaks, prominences):
        if prom < (1.0 - HALF_POWER) * amp[p]:
            continue
        level = amp[p] * HALF_POWER
        i1, i2 = _crossing(amp, p, level, -1), _crossing(amp, p, level, +1)
        reasons = []
        if curve.quality[p] & Quality.LOW_SNR:
            reasons.append("noise")
        if i1 is None or i2 is None:
            reasons.append("data edge")
            out.append(_unbounded_peak(curve, p, i1, i2, reasons))
            continue
        lo_i, hi_i = int(math.floor(i1)), int(math.ceil(i2)) + 1
        flags = int(np.bitwise_or.reduce(curve.quality[lo_i:hi_i].astype(np.int64)))
        if flags & (Quality.SETTLING | Quality.DROPPED_INPUT):
            reasons.append("data edge")
        n1, n2 = _at(rpm, i1), _at(rpm, i2)
        reasons += _sweep_problems(rpm, rate, lo_i, hi_i, n1, n2)
        n_peak, a_peak = _refine_peak(rpm, amp, p, i1, i2)
        dphi = _at(lag, i2) - _at(lag, i1)
        rpm_phase = _phase_midpoint(rpm, lag, i1, i2)
        af = n_peak / abs(n2 - n1) if n2 != n1 else math.inf
        if not af <= MAX_PLAUSIBLE_AF:
            reasons.append("absurd AF")
        if abs(dphi) < min_phase_change_deg:
            reasons.append("no phase turn")
        margin = required = ok = None
        if rng is not None and not reasons:
            margin, side = separation_margin_pct(n_peak, rng)
            required = required_separation_margin_pct(af, side)
            ok = bool(af < AF_CRITICALLY_DAMPED or margin >= required)
        out.append(CriticalSpeed(
            rpm=float(sign * n_peak), rpm_phase=None if rpm_phase is None else
            float(sign * rpm_phase), order=curve.order.name,
            probe=curve.channel, unit=curve.unit, time_s=float(curve.times[p]),
            direction="run-up" if n2 > n1 else "coast-down",
            peak_amplitude_0pk=float(a_peak), peak_amplitude_pkpk=float(2.0 * a_peak),
            half_power_rpm=(min(float(sign * n1), float(sign * n2)),
                            max(float(sign * n1), float(sign * n2))),
            amplification_factor=float(af), phase_change_deg=float(dphi),
            is_resonance=not reasons,
            separation_margin_pct=margin, required_margin_pct=required, margin_ok=ok,
            flags=flags, reasons=tuple(reasons)))
    return out


def _sweep_problems(rpm, rate, lo_i: int, hi_i: int, n1: float, n2: float) -> list[str]:
    """'not swept' / 'sweep edge' for the half-power band rows lo_i..hi_i-1 (module doc)."""
    sign = 1.0 if n2 >= n1 else -1.0
    swept = sign * rate >= MIN_SWEEP_RATE_RPM_S
    if n1 == n2 or not swept[lo_i:hi_i].all():
        return ["not swept"]
    # the ramp through the band: the swept rows around it
    start, end = lo_i, hi_i - 1
    while start > 0 and swept[start - 1]:
        start -= 1
    while end + 1 < len(rpm) and swept[end + 1]:
        end += 1
    need = SWEEP_EDGE_BANDS * abs(n2 - n1)
    if abs(n1 - rpm[start]) < need or abs(rpm[end] - n2) < need:
        return ["sweep edge"]
    return []


def shaft_sense(speed_rpm: np.ndarray) -> float:
    """−1 for a shaft turning backward over the record (counter-rotating HP), else +1."""
    return -1.0 if len(speed_rpm) and float(np.median(speed_rpm)) < 0.0 else 1.0


def _unbounded_peak(curve: BodeCurve, p: int, i1, i2, reasons) -> CriticalSpeed:
    """A peak whose half-power level is not reached on one side: no AF, no phase turn."""
    rpm = curve.speed_rpm
    sign = shaft_sense(rpm)
    ends = [_at(rpm, i) if i is not None else math.nan for i in (i1, i2)]
    return CriticalSpeed(
        rpm=float(rpm[p]), rpm_phase=None, order=curve.order.name, probe=curve.channel,
        unit=curve.unit, time_s=float(curve.times[p]),
        direction="run-up" if p + 1 < len(rpm) and sign * rpm[p + 1] >= sign * rpm[p]
        else "coast-down",
        peak_amplitude_0pk=float(curve.amplitude_0pk[p]),
        peak_amplitude_pkpk=float(2.0 * curve.amplitude_0pk[p]),
        half_power_rpm=(ends[0], ends[1]), amplification_factor=math.nan,
        phase_change_deg=math.nan, is_resonance=False, separation_margin_pct=None,
        required_margin_pct=None, margin_ok=None,
        flags=int(curve.quality[p]), reasons=tuple(reasons))


def _crossing(amp: np.ndarray, p: int, level: float, direction: int) -> float | None:
    """Fractional index where amp falls to `level` walking from peak p."""
    i = p
    while 0 <= i + direction < len(amp) and amp[i + direction] > level:
        i += direction
    j = i + direction
    if not 0 <= j < len(amp):
        return None
    frac = (amp[i] - level) / (amp[i] - amp[j])
    return i + direction * frac


def _at(values: np.ndarray, fidx: float) -> float:
    i = min(int(math.floor(fidx)), len(values) - 2)
    f = fidx - i
    return float(values[i] * (1.0 - f) + values[i + 1] * f)


def _refine_peak(rpm, amp, p, i1, i2) -> tuple[float, float]:
    """Vertex of a least-squares parabola amp(rpm) through the samples >= 0.97 peak."""
    lo, hi = p, p
    while lo - 1 > i1 and amp[lo - 1] >= PEAK_FIT_LEVEL * amp[p]:
        lo -= 1
    while hi + 1 < i2 and amp[hi + 1] >= PEAK_FIT_LEVEL * amp[p]:
        hi += 1
    if hi - lo < 2:
        return float(rpm[p]), float(amp[p])
    x = rpm[lo:hi + 1] - rpm[p]
    c2, c1, c0 = np.polyfit(x, amp[lo:hi + 1], 2)
    if c2 >= 0:
        return float(rpm[p]), float(amp[p])
    xv = -c1 / (2.0 * c2)
    if not min(x) <= xv <= max(x):
        return float(rpm[p]), float(amp[p])
    return float(rpm[p] + xv), float(c0 - c1 * c1 / (4.0 * c2))


def _phase_midpoint(rpm, lag, i1, i2) -> float | None:
    target = 0.5 * (_at(lag, i1) + _at(lag, i2))
    lo, hi = int(math.floor(i1)), int(math.ceil(i2))
    seg = lag[lo:hi + 1] - target
    s = np.nonzero(np.sign(seg[:-1]) * np.sign(seg[1:]) <= 0)[0]
    if not len(s):
        return None
    k = int(s[0])
    denom = seg[k] - seg[k + 1]
    f = 0.0 if denom == 0 else seg[k] / denom
    return float(rpm[lo + k] * (1 - f) + rpm[lo + k + 1] * f)
