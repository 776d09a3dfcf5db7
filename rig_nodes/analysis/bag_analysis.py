"""Offline order analysis of a recorded run: bag in, critical speeds and report out.

    analysis = analyze_bag("bags/run1", "reports/run1", schedule="runup")
    analysis.critical_speeds          # list[CriticalSpeed] (rig_nodes.analysis.bode)
    analysis.to_dict()                # what summary.json holds
    analysis.files                    # {"summary": Path, "bode_1xLP": Path, ...}

Steps: `read_bag_record` (probe samples + shaft angles, split at dropped
blocks) -> offline zero-phase tracker (`track_orders`) over each contiguous
segment with one bandwidth and passband for the whole run -> Bode/polar data
of the 1x orders -> critical speeds with the API 684 amplification factor and
the separation margin to each shaft's operating range (operating_ranges.py)
-> PNGs (Bode and polar per 1x order, the order map of the probe with the
largest 1x response), ``bode.csv`` and ``summary.json``.

The automatic bandwidth comes from the fastest sweep and the longest segment
(tracker.choose_bandwidth: it always fits, so a short run, a dwell or a
coast-down is analysed with the defaults).  Amplitude peaks that fail the
tests of bode.py (noise, edge of the data or of a ramp, constant speed, an
absurd AF, no phase turn) are kept as `rejected_peaks` with their reasons,
summed up in one warning per order.  Estimates within one settling time of a
gap carry DROPPED_INPUT, like the streaming tracker's.

Critical speeds read off a run-up are those of the swept response: a
resonance crossed at a finite rate peaks later than the steady-state response
(run-up above it, coast-down below it; at 100 r/min/s by 0.2-0.8 % on the
default rotor, tests/unit/analysis/test_analyzer_on_simulator.py);
``speed_rate_rpm_per_s`` in each entry says at which rate it was crossed.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from rig_nodes import validation
from rig_nodes.analysis import bandwidth as bw
from rig_nodes.analysis import inputs
from rig_nodes.analysis.bag_record import (
    KEYPHASOR_TOPIC,
    PROBES_TOPIC,
    SHAFT_TOPIC,
    BagRecord,
    read_bag_record,
)
from rig_nodes.analysis.bode import REJECTIONS, CriticalSpeed, bode_curves, find_critical_speeds
from rig_nodes.analysis.coincidence import notes as coincidence_notes
from rig_nodes.analysis.error_bound import bound_deg, reflag_close_orders
from rig_nodes.analysis.operating_ranges import Ranges, resolve_ranges
from rig_nodes.analysis.orders import parse_orders, shafts_of
from rig_nodes.analysis.quality import Quality
from rig_nodes.analysis.result import OrderTrackResult
from rig_nodes.analysis.spectrum import plot_waterfall, record_waterfalls, spectrum_summary
from rig_nodes.analysis.sweep_correction import steady_state_estimates
from rig_nodes.analysis.tracker import (
    DEFAULT_OUTPUT_RATE_HZ,
    choose_bandwidth,
    record_order_frequencies,
    record_passband,
    track_orders,
)
from rig_nodes.errors import RigError
from rig_nodes.units import RPM_PER_RAD_S

SUMMARY_FILE = "summary.json"
BODE_TABLE_FILE = "bode.csv"
BODE_TABLE_RATE_HZ = 20.0          # rows per second and curve in bode.csv
CONVENTIONS = {
    "amplitude": "0-pk (A) and pk-pk (2A) of u = A cos(n Psi + phi), in the probe unit",
    "math_phase_deg": "phi of A cos(n Psi + phi), degrees in (-180, 180]",
    "phase_lag_deg": "Bently phase lag (-phi) mod 360, degrees in [0, 360): shaft angle from "
                     "the keyphasor mark to the next positive peak",
    "speed_rpm": "r/min of the shaft the order belongs to (1xLP: LP, 1xHP: HP; a combination "
                 "of both shafts: LP)",
    "orders": "n xSHAFT (n rational) or a xLP + b xHP (integers); n Psi of an order is its "
              "carrier sign(f) (a Psi_LP + b Psi_HP), f = a Omega_LP + b Omega_HP: the phase is "
              "that of a forward-turning carrier, frequency_hz = |f| (docs/orders_and_spectra.md)",
    "shaft_angle": "Psi = integral of the shaft speed, 0 at the keyphasor mark",
    "separation_margin_pct": "API 684: (N_min - Nc)/N_min below, (Nc - N_mcs)/N_mcs above "
                             "the operating range; negative inside it",
    "critical_speed": "amplitude peak of this run's 1x Bode data (parabola through the top "
                      "3 %); a resonance crossed at a finite rate peaks late: on a run-up "
                      "above the steady-state critical speed, on a coast-down below it, by "
                      "an amount that grows with speed_rate_rpm_per_s (0.2-0.8 % at 100 "
                      "r/min/s on the default rotor)",
}


@dataclass
class BagAnalysis:
    bag: Path
    record: BagRecord = field(repr=False)
    result: OrderTrackResult = field(repr=False)
    critical_speeds: list[CriticalSpeed]
    operating_range_rpm: Ranges
    operating_range_source: str
    warnings: list[str] = field(default_factory=list)
    files: dict[str, Path] = field(default_factory=dict)
    rejected_peaks: list[CriticalSpeed] = field(default_factory=list)   # and why (reasons)
    waterfalls: list = field(default_factory=list, repr=False)   # spectrum.Waterfall per station
    faults: dict[str, Any] = field(default_factory=dict)   # the bag's fault labels (/rig/faults)
    # (order, probe, time_s) of a critical -> its sweep-corrected estimate (sweep_correction)
    steady_states: dict = field(default_factory=dict, repr=False)
    # (n, K, C) close-order error bound of each estimate, percent (error_bound.py)
    error_bound_pct: np.ndarray | None = field(default=None, repr=False)
    slow_roll_vectors: np.ndarray | None = field(default=None, repr=False)   # (K, C) 0-pk

    # -- summary ---------------------------------------------------------------------------
    def critical_speed_dicts(self) -> list[dict[str, Any]]:
        out = []
        rate = _speed_rates(self.result)
        for cs in self.critical_speeds:
            d = cs.to_dict()
            d["shaft"] = self.result.orders[self.result.order_index(cs.order)].shaft
            d["speed_rate_rpm_per_s"] = float(np.interp(cs.time_s, self.result.times,
                                                        rate[d["shaft"]]))
            r = self.operating_range_rpm.get(d["shaft"])
            d["operating_range_rpm"] = list(r) if r else None
            d.update(self._bound_at(cs))
            est = self.steady_states.get((cs.order, cs.probe, cs.time_s))
            d.update(est.to_dict() if est is not None else
                     {"steady_state_rpm": None, "steady_state_rpm_std": None,
                      "sweep_shift_pct": None})
            out.append(d)
        return out

    def _slow_roll_dict(self) -> dict[str, Any] | None:
        if self.slow_roll_vectors is None:
            return None
        res, u = self.result, self.result.unit
        return {"speed_range_rpm": res.meta.get("slow_roll_rpm"),
                "subtracted": {f"{o.name} {ch}": {
                    f"amplitude_pkpk_{u}": float(2 * abs(self.slow_roll_vectors[k, c])),
                    "phase_lag_deg": float(np.mod(-np.degrees(np.angle(
                        self.slow_roll_vectors[k, c])), 360.0))}
                    for k, o in enumerate(res.orders)
                    for c, ch in enumerate(res.channel_names)}}

    def _bound_at(self, cs: CriticalSpeed) -> dict[str, Any]:
        """The close-order error bound of the estimate at a critical speed's peak."""
        if self.error_bound_pct is None:
            return {}
        res = self.result
        i = int(np.argmin(np.abs(res.times - cs.time_s)))
        pct = float(self.error_bound_pct[i, res.order_index(cs.order),
                                         res.channel_index(cs.probe)])
        return {"close_order_error_bound_pct": pct,
                "close_order_error_bound_deg": float(bound_deg(pct))}

    def to_dict(self) -> dict[str, Any]:
        rec, res = self.record, self.result
        peak = {}
        # every tracked order (a fault's 2x, sub-harmonics, combination lines), not only 1x
        for cv in bode_curves(res, orders=list(res.orders)):
            key = f"{cv.order.name} {cv.channel}"
            good = cv.quality == 0
            amp = cv.amplitude_0pk[good] if good.any() else np.zeros(1)
            i = int(np.argmax(amp))
            peak[key] = {f"max_amplitude_0pk_{res.unit}": float(amp[i]),
                         f"max_amplitude_pkpk_{res.unit}": float(2 * amp[i]),
                         "at_speed_rpm": float(cv.speed_rpm[good][i]) if good.any() else None}
        return _jsonable({
            "bag": str(self.bag),
            "conventions": CONVENTIONS,
            "record": {
                "channels": list(rec.channel_names), "unit": rec.unit,
                "sample_rate_hz": rec.fs_hz, "duration_s": rec.duration_s,
                "start_time_s": rec.segments[0].t0 if rec.segments else None,
                "blocks": rec.blocks, "segments": len(rec.segments),
                "gaps_s": [list(g) for g in rec.gaps], "lost_blocks": rec.lost_blocks,
                "angle_source": rec.angle_source, "bag_complete": rec.bag_complete,
                "schedule": rec.schedule_name,
            },
            "tracking": {
                "orders": [o.name for o in res.orders], "method": res.method,
                "bandwidth_hz": res.bandwidth_hz,
                "bandwidth_source": res.meta.get("bandwidth_source"),
                "estimation_rate_hz": res.fs_estimation_hz,
                "output_rate_hz": _output_rate(res), "estimates": len(res),
                "quality_bits": {q.name: int(q.value) for q in Quality},
                "flagged_estimates": res.flags_summary(),
                "orders_too_close": res.meta.get("orders_too_close"),
            },
            "slow_roll": self._slow_roll_dict(),
            "operating_range_rpm": {k: list(v) for k, v in self.operating_range_rpm.items()},
            "operating_range_source": self.operating_range_source,
            "critical_speeds": self.critical_speed_dicts(),
            "rejected_peaks": [{"order": c.order, "probe": c.probe, "rpm": c.rpm,
                                "time_s": c.time_s, "amplification_factor":
                                c.amplification_factor,
                                f"peak_amplitude_0pk_{c.unit}": c.peak_amplitude_0pk,
                                "reasons": list(c.reasons)}
                               for c in self.rejected_peaks],
            "rejection_reasons": REJECTIONS,
            "peak_response": peak,
            "coincident_orders": res.coincidences(),
            **({"spectrum": spectrum_summary(self.waterfalls)} if self.waterfalls else {}),
            "faults": self.faults.get("faults", []),
            "fault_labels": self.faults.get("history", []),
            "files": {k: p.name for k, p in self.files.items()},
            "warnings": list(self.warnings),
        })

    def table(self) -> str:
        """Critical speeds as a text table (what `rig analyze` prints)."""
        u = self.result.unit
        head = (f"{'order':6} {'probe':6} {'r/min':>8} {'steady':>8} {'AF':>6} {f'{u} 0-pk':>9} "
                f"{f'{u} pk-pk':>9} {'dphase':>7} {'margin %':>9} {'req %':>6} {'margin':6} "
                "flags")
        lines = [f"bag {self.bag}: {self.record.duration_s:.1f} s at "
                 f"{self.record.fs_hz:g} Hz, {len(self.record.channel_names)} probes, "
                 f"angles from {self.record.angle_source}; bandwidth "
                 f"{self.result.bandwidth_hz:.3g} Hz", head, "-" * len(head)]
        for cs in self.critical_speeds:
            margin = "-" if cs.separation_margin_pct is None else f"{cs.separation_margin_pct:.1f}"
            req = "-" if cs.required_margin_pct is None else f"{cs.required_margin_pct:.1f}"
            ok = {None: "-", True: "ok", False: "FAIL"}[cs.margin_ok]
            est = self.steady_states.get((cs.order, cs.probe, cs.time_s))
            steady = "-" if est is None else f"{est.rpm:.1f}"
            lines.append(f"{cs.order:6} {cs.probe:6} {cs.rpm:8.1f} {steady:>8} "
                         f"{cs.amplification_factor:6.2f} "
                         f"{cs.peak_amplitude_0pk:9.3f} {cs.peak_amplitude_pkpk:9.3f} "
                         f"{cs.phase_change_deg:7.1f} {margin:>9} {req:>6} {ok:6} "
                         f"{','.join(cs.flag_names) or 'ok'}")
        if not self.critical_speeds:
            lines.append("(no critical speed found on the 1x Bode curves)")
        lines.append(f"operating range: {self.operating_range_source}"
                     + "".join(f"; {k.upper()} {lo:g}-{hi:g} r/min"
                               for k, (lo, hi) in self.operating_range_rpm.items()))
        lines.append("r/min of the order's shaft: the run-up peak and its steady-state estimate "
                     "(the sweep taken out, docs/analysis.md); amplitudes 0-pk and pk-pk; "
                     "AF = API 684 "
                     "amplification factor; dphase = change of the Bently phase lag between "
                     "the half-power points, deg; margin = API 684 separation margin")
        for f in self.faults.get("faults", []):
            end = "" if f.get("end_s") is None else f"-{f['end_s']:g}"
            lines.append(f"fault {f.get('id')}: {f.get('kind')} from {f.get('start_s', 0):g}{end} "
                         f"s{'' if f.get('acted') else ' (never acted)'}: "
                         + ", ".join(f"{k}={val}" for k, val in f.get("params", {}).items()))
        lines += [f"warning: {w}" for w in self.warnings]
        return "\n".join(lines)

    # -- files -----------------------------------------------------------------------------
    def write(self, output_dir, plots: bool = True) -> dict[str, Path]:
        """Write the PNGs, bode.csv and summary.json into `output_dir` (created)."""
        out = Path(output_dir)
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise RigError(f"output directory {str(out)!r}: cannot be created "
                           f"({exc.strerror})") from None
        files: dict[str, Path] = {}
        res = self.result
        ones = [o for o in res.orders if o.harmonic == 1]
        if plots:
            from rig_nodes.analysis.engineer_plots import write_engineer_plots
            files.update(write_engineer_plots(self, out))    # Bode, polar, orbits
            ch = self.strongest_channel()
            files["order_map"] = out / f"order_map_{ch}.png"
            res.plot_order_map(files["order_map"], channel=ch)
            for wf in self.waterfalls:
                files[f"waterfall_{wf.station}"] = out / f"waterfall_{wf.station}.png"
                plot_waterfall(wf, files[f"waterfall_{wf.station}"],
                               orders=[o.name for o in res.orders])
        files["bode_table"] = out / BODE_TABLE_FILE
        self._write_bode_table(files["bode_table"], ones)
        files["summary"] = out / SUMMARY_FILE
        self.files = files
        files["summary"].write_text(json.dumps(self.to_dict(), indent=1) + "\n")
        return files

    def strongest_channel(self) -> str:
        """The probe with the largest unflagged 1x amplitude (for the order map)."""
        res = self.result
        best, name = -1.0, res.channel_names[0]
        for cv in bode_curves(res):
            good = cv.quality == 0
            if good.any() and cv.amplitude_0pk[good].max() > best:
                best, name = float(cv.amplitude_0pk[good].max()), cv.channel
        return name

    def _write_bode_table(self, path: Path, orders) -> None:
        res = self.result
        rate = _output_rate(res) or BODE_TABLE_RATE_HZ
        step = max(1, int(round(rate / BODE_TABLE_RATE_HZ)))
        u = res.unit
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["time_s", "order", "probe", "speed_rpm", f"amplitude_0pk_{u}",
                        f"amplitude_pkpk_{u}", "phase_lag_deg", "math_phase_deg", "quality",
                        "error_bound_pct"])
            for cv in bode_curves(res, orders=orders or None):
                sel = slice(None, None, step)
                amp, lag, phase = cv.amplitude_0pk[sel], cv.phase_lag_deg[sel], \
                    cv.math_phase_deg[sel]
                bound = (np.full(len(cv.times), np.nan) if self.error_bound_pct is None else
                         self.error_bound_pct[:, res.order_index(cv.order),
                                              res.channel_index(cv.channel)])[sel]
                for t, n, a, pl, ph, q, b in zip(cv.times[sel], cv.speed_rpm[sel], amp, lag,
                                                 phase, cv.quality[sel], bound):
                    w.writerow([f"{t:.4f}", cv.order.name, cv.channel, f"{n:.2f}", f"{a:.6g}",
                                f"{2 * a:.6g}", f"{pl:.3f}", f"{ph:.3f}", int(q),
                                "" if not np.isfinite(b) else f"{b:.3g}"])


def one_per_resonance(criticals: list[CriticalSpeed]) -> list[CriticalSpeed]:
    """The probe with the largest peak of each resonance (criticals whose speeds fall in
    one another's half-power band are one resonance seen by several probes): what the
    Bode plot labels, so that 8 probes do not print 8 overlapping labels."""
    groups: list[list[CriticalSpeed]] = []
    for cs in sorted(criticals, key=lambda c: c.rpm):
        if groups and cs.half_power_rpm[0] <= groups[-1][0].rpm <= cs.half_power_rpm[1]:
            groups[-1].append(cs)
        else:
            groups.append([cs])
    return [max(g, key=lambda c: c.peak_amplitude_0pk) for g in groups]


def rejection_notes(rejected: list[CriticalSpeed]) -> list[str]:
    """One line per order: how many amplitude peaks were not taken as critical speeds, where,
    and why (bode.REJECTIONS; a peak may fail several tests)."""
    notes = []
    for order in sorted({c.order for c in rejected}):
        peaks = [c for c in rejected if c.order == order]
        counts = {r: sum(r in c.reasons for c in peaks) for r in REJECTIONS}
        why = ", ".join(f"{r} {n}" for r, n in counts.items() if n)
        rpm = [c.rpm for c in peaks]
        notes.append(f"{order}: {len(peaks)} amplitude peak{'s' if len(peaks) > 1 else ''} "
                     f"at {min(rpm):.0f}-{max(rpm):.0f} r/min not taken as critical speeds "
                     f"({why}; rejected_peaks in {SUMMARY_FILE} says why)")
    return notes


def analyze_bag(bag_path, output_dir=None, *, orders: Any = None, bandwidth_hz: Any = None,
                operating_range_rpm: Any = None, schedule: Any = None, plots: bool = True,
                probes_topic: str = PROBES_TOPIC, shaft_topic: str = SHAFT_TOPIC,
                keyphasor_topic: str = KEYPHASOR_TOPIC,
                output_rate_hz: float = DEFAULT_OUTPUT_RATE_HZ, spectrum: bool = False,
                spectrum_window_s: Any = None, slow_roll_rpm: Any = None) -> BagAnalysis:
    """Analyse one recorded run (see the module doc); with `output_dir`, write the report.

    orders: tracked orders (default 1xLP, 1xHP, 2xLP, 2xHP; critical speeds come from
    the 1x ones).  bandwidth_hz: None = automatic (sqrt of the fastest sweep rate).
    operating_range_rpm / schedule: see operating_ranges.py (default: the schedule the
    bag recorded on /rig/schedule_state, if any).  slow_roll_rpm: (low, high) r/min of
    the order's shaft: subtract the mean vector there (slow_roll.py).  Problems (damage,
    dropped blocks) are warnings (`BagAnalysis.warnings`), bad arguments RigError.
    Orders that coincide under the run's speed law are tracked once and named in a
    warning (coincidence.py).  spectrum: also the full spectrum and waterfall of each
    x/y probe pair (spectrum.py; `spectrum_window_s`, default 1 s).
    """
    order_list = parse_orders(orders)
    if spectrum_window_s is not None:       # refused before the work, not after it
        spectrum_window_s = validation.number("spectrum_window_s", spectrum_window_s,
                                              low=0.01, high=60.0, unit="s")
        spectrum = True
    ranges, source, notes = resolve_ranges(operating_range_rpm, schedule)
    record = read_bag_record(bag_path, probes_topic=probes_topic, shaft_topic=shaft_topic,
                             keyphasor_topic=keyphasor_topic, shafts=shafts_of(order_list))
    if not ranges and operating_range_rpm is None and schedule is None:
        recorded = record.schedule_name
        if not recorded:            # a batch run: the simulator's ready line names it
            from rig_nodes.bag.rig_info import logged_run
            recorded = logged_run(bag_path).get("schedule")
            recorded = None if recorded == "inline" else recorded
        ranges, source, notes = resolve_ranges(recorded_schedule=recorded)
    result, notes_track = track_record(record, order_list, bandwidth_hz, output_rate_hz)
    slow_roll = None
    if slow_roll_rpm is not None:
        from rig_nodes.analysis.slow_roll import compensate
        result, slow_roll = compensate(result, slow_roll_rpm)
    result, bound = reflag_close_orders(result)
    criticals: list[Any] = []
    rejected: list[Any] = []
    for o in [o for o in result.orders if o.harmonic == 1]:
        for cs in find_critical_speeds(result, ranges.get(o.shaft), orders=[o],
                                       include_rejected=True):
            (criticals if cs.is_resonance else rejected).append(cs)
    criticals.sort(key=lambda c: (c.time_s, c.order, c.probe))
    analysis = BagAnalysis(Path(bag_path), record, result, criticals, ranges, source,
                           record.warnings + notes + notes_track + rejection_notes(rejected)
                           + coincidence_notes(result.coincidences()),
                           rejected_peaks=rejected,
                           steady_states=steady_state_estimates(result, criticals),
                           error_bound_pct=bound, slow_roll_vectors=slow_roll)
    if spectrum:
        analysis.waterfalls = record_waterfalls(record, result.orders,
                                                window_s=spectrum_window_s)
        if not analysis.waterfalls:
            analysis.warnings.append(
                f"no full spectrum: no x/y probe station, or no segment as long as the "
                f"spectrum window ({spectrum_window_s or 1.0:g} s)")
    from rig_nodes.faults.labels import read_fault_labels
    analysis.faults = read_fault_labels(bag_path)
    if output_dir is not None:
        analysis.write(output_dir, plots=plots)
    return analysis


def track_record(record: BagRecord, orders, bandwidth_hz: Any = None,
                 output_rate_hz: float = DEFAULT_OUTPUT_RATE_HZ
                 ) -> tuple[OrderTrackResult, list[str]]:
    """Offline tracker over every segment with one bandwidth and one passband.

    The automatic bandwidth and the passband are those of the whole run (the fastest
    sweep, the highest order frequency), so all segments are estimated alike."""
    order_list = parse_orders(orders)
    shafts = shafts_of(order_list)
    freqs = [_order_freqs(seg, order_list, record.fs_hz) for seg in record.segments]
    passband = max(record_passband(f) for f, _ in freqs)
    sweep = max(bw.max_sweep_rate(f, dt) for f, dt in freqs)
    longest_s = max(seg.n_samples for seg in record.segments) / record.fs_hz
    # automatic: from the fastest sweep and the longest segment; the passband widens
    # until the bandwidth fits the estimation rate (a short or steady run included)
    bandwidth_hz, source, passband = choose_bandwidth(
        record.fs_hz, inputs.optional_positive("bandwidth_hz", bandwidth_hz, "Hz"), sweep,
        longest_s, passband, widen_passband=True)
    parts, notes = [], []
    ok_segments = []
    for seg in record.segments:
        try:
            part = track_orders(seg.probes, {s: seg.angles[s] for s in shafts}, record.fs_hz,
                                order_list, bandwidth_hz, channel_names=record.channel_names,
                                unit=record.unit, t0=seg.t0, output_rate_hz=output_rate_hz,
                                max_order_hz=passband)
        except RigError as exc:
            if "too short" not in str(exc):
                raise
            notes.append(f"segment at {seg.t0:.3f} s ({seg.n_samples} samples) too short to "
                         "track; skipped")
            continue
        parts.append(part)
        ok_segments.append(seg)
    if not parts:
        raise RigError(f"bag {str(record.path)!r}: no segment long enough to track "
                       f"({record.n_samples} samples in {len(record.segments)} segments)")
    result = OrderTrackResult.concatenate(parts)
    result.meta["bandwidth_source"] = source
    result = _flag_gaps(result, ok_segments, record.fs_hz)
    return result, notes


def _flag_gaps(result: OrderTrackResult, segments, fs: float) -> OrderTrackResult:
    """Within one settling time of a gap: DROPPED_INPUT instead of SETTLING before it,
    DROPPED_INPUT with SETTLING after it (the streaming tracker's convention)."""
    if len(segments) < 2:
        return result
    settle = bw.settling_time(result.bandwidth_hz)
    q = result.quality.copy()
    t = result.times
    dropped, settling = np.uint8(Quality.DROPPED_INPUT), np.uint8(Quality.SETTLING)
    for a, b in zip(segments, segments[1:]):
        end, start = a.t0 + a.n_samples / fs, b.t0
        before = (t <= end) & (t > end - settle)
        after = (t >= start) & (t < start + settle)
        q[before] = (q[before] & ~settling) | dropped
        q[after] |= dropped
    return replace(result, quality=q)


def _order_freqs(seg, orders, fs: float) -> tuple[np.ndarray, float]:
    shafts = shafts_of(orders)
    angles = np.column_stack([seg.angles[s] for s in shafts])
    return record_order_frequencies(angles, shafts, orders, fs)


def _speed_rates(result: OrderTrackResult) -> dict[str, np.ndarray]:
    """d(speed)/dt of each shaft at the estimate times, r/min/s."""
    out = {}
    for s, w in result.shaft_speed_rad_s.items():
        rpm = w * RPM_PER_RAD_S
        out[s] = np.gradient(rpm, result.times) if len(rpm) > 1 else np.zeros_like(rpm)
    return out


def _output_rate(result: OrderTrackResult) -> float | None:
    if len(result.times) < 2:
        return None
    return float(1.0 / np.median(np.diff(result.times)))


def _jsonable(x):
    """Plain JSON: numpy scalars to Python, non-finite floats to null."""
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.generic):
        x = x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x
