"""The report of a rig run: measured critical speeds next to the model's.

The analyzer finds a critical speed as the peak of a 1× order's Bode curve at
a probe (with its phase change and amplification factor). The model predicts
it as the crossing of the order's excitation line with a forward-whirl branch
of the Campbell diagram (for the default model and 1×LP these are the paper's
Table 1, 3528 and 4524 r/min). Each measured critical is paired with the
nearest forward crossing of the same excitation, compared in the order's own
shaft speed (LP r/min for 1×LP, HP r/min for 1×HP).

The measured critical speed is the analyzer's sweep-corrected steady-state
estimate (rig_nodes/analysis/sweep_correction.py: a one-mode fit of the swept
response along the recorded speed path); the raw run-up peak is kept beside
it (`runup_peak_rpm`). Where the fit gives nothing the raw peak stands and
`measured_method` says so.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rig_nodes.model.campbell import CampbellResult, campbell
from rig_nodes.model.system import RotorSystem
from rig_nodes.units import RAD_S_PER_RPM

TABLE_1_RPM = (3528.0, 4524.0)     # paper, first two critical speeds (1×LP, forward)


@dataclass
class CriticalComparison:
    order: str                # "1xLP" / "1xHP"
    probe: str
    measured_rpm: float       # steady-state estimate (sweep-corrected), else the raw peak
    predicted_rpm: float | None          # Campbell: forward crossing of the order's line
    mode: str = ""            # character of the predicted mode
    amplification_factor: float | None = None
    model_peak_rpm: float | None = None  # peak of the model's steady-state response at the probe
    runup_peak_rpm: float | None = None  # the raw peak of the swept Bode data
    measured_rpm_std: float | None = None    # 1-sigma of the steady-state estimate
    measured_method: str = "sweep-corrected"  # or "run-up peak" (the fit failed)
    extra: dict = field(default_factory=dict)

    @property
    def station(self) -> str:
        """The probe's plane without its direction: D1_x, D1_y -> D1."""
        base, _, axis = self.probe.rpartition("_")
        return base if base and axis in ("x", "y") else self.probe

    @property
    def direction(self) -> str:
        base, _, axis = self.probe.rpartition("_")
        return axis if base and axis in ("x", "y") else ""

    @property
    def error_vs_model_peak_pct(self) -> float | None:
        if self.model_peak_rpm is None:
            return None
        return 100.0 * (self.measured_rpm / self.model_peak_rpm - 1.0)

    @property
    def error_pct(self) -> float | None:
        if self.predicted_rpm is None:
            return None
        return 100.0 * (self.measured_rpm / self.predicted_rpm - 1.0)

    def to_dict(self) -> dict:
        raw_err = (None if self.model_peak_rpm is None or self.runup_peak_rpm is None
                   else 100.0 * (self.runup_peak_rpm / self.model_peak_rpm - 1.0))
        return {"order": self.order, "probe": self.probe, "measured_rpm": self.measured_rpm,
                "measured_rpm_std": self.measured_rpm_std,
                "measured_method": self.measured_method,
                "runup_peak_rpm": self.runup_peak_rpm,
                "predicted_rpm": self.predicted_rpm, "error_pct": self.error_pct,
                "model_peak_rpm": self.model_peak_rpm,
                "error_vs_model_peak_pct": self.error_vs_model_peak_pct,
                "runup_peak_error_vs_model_peak_pct": raw_err,
                "mode": self.mode, "amplification_factor": self.amplification_factor,
                **self.extra}


def model_predictions(system: RotorSystem, lp_max_rpm: float, ratio: float | None = None,
                      hp_law=None, n_speeds: int = 200) -> CampbellResult:
    lp = np.linspace(0.0, 1.1 * lp_max_rpm, n_speeds) * RAD_S_PER_RPM
    return campbell(system, lp, ratio=ratio, hp_law=hp_law)


def steady_state_peaks(system: RotorSystem, unbalances, lp_rpm: np.ndarray, ratio=None,
                       hp_law=None) -> dict[tuple[str, str], np.ndarray]:
    """(order, probe) -> shaft speeds (r/min of the order's shaft) of the local maxima of
    the model's steady-state unbalance response (1× orders)."""
    from rig_nodes.model.unbalance import unbalance_response
    lp = np.asarray(lp_rpm) * RAD_S_PER_RPM
    hp = None if hp_law is None else np.asarray(hp_law(lp))
    res = unbalance_response(system, unbalances, lp, ratio=ratio, hp_speeds=hp)
    out = {}
    for order, speed in (("1xLP", res.lp_rpm), ("1xHP", res.hp_rpm)):
        amp = np.abs(res.probes(order))
        for c, probe in enumerate(res.probe_names()):
            a = amp[:, c]
            k = np.nonzero((a[1:-1] > a[:-2]) & (a[1:-1] >= a[2:]))[0] + 1
            # Refine each grid peak by the vertex of the parabola through its neighbours.
            den = a[k - 1] - 2 * a[k] + a[k + 1]
            shift = np.where(den != 0, 0.5 * (a[k - 1] - a[k + 1]) / np.where(den == 0, 1, den), 0)
            out[(order, probe)] = np.interp(k + shift, np.arange(len(speed)), speed)
    return out


def compare(measured: list[dict], predictions: CampbellResult,
            peaks: dict | None = None) -> list[CriticalComparison]:
    """Pair each measured 1× critical (its sweep-corrected speed if the analysis has one,
    else its raw peak) with the nearest forward crossing of its line (and with the
    nearest steady-state response peak at its probe, if given)."""
    out = []
    for m in measured:
        order = m["order"]
        steady = m.get("steady_state_rpm")
        rpm = float(steady) if steady is not None else float(m["rpm"])
        shaft = order.split("x", 1)[1]                    # "LP" or "HP"
        harmonic = int(order.split("x", 1)[0])
        # The crossings an unbalance of that shaft drives: forward ones, backward ones
        # for a counter-rotating HP spool (docs/conventions.md); speeds compared unsigned.
        crossings = [c for c in predictions.critical_speeds if c.excitation == shaft
                     and c.order == harmonic and c.unbalance_resonance]
        key = "lp_rpm" if shaft == "LP" else "hp_rpm"
        best = min(crossings, key=lambda c: abs(abs(getattr(c, key)) - abs(rpm)),
                   default=None)
        extra = {k: m[k] for k in ("peak_amplitude_pkpk", "unit", "phase_change_deg",
                                   "separation_margin_pct", "required_margin_pct", "flags",
                                   "speed_rate_rpm_per_s", "sweep_shift_pct", "fit_mode_rpm",
                                   "fit_damping_ratio")
                 if k in m}
        candidates = (peaks or {}).get((order, m["probe"]), np.array([]))
        model_peak = (float(candidates[np.argmin(np.abs(candidates - rpm))])
                      if len(candidates) else None)
        out.append(CriticalComparison(
            order=order, probe=m["probe"], measured_rpm=rpm, runup_peak_rpm=float(m["rpm"]),
            measured_rpm_std=m.get("steady_state_rpm_std"),
            measured_method="sweep-corrected" if steady is not None else "run-up peak",
            predicted_rpm=None if best is None else float(getattr(best, key)),
            mode="" if best is None else best.mode,
            amplification_factor=m.get("amplification_factor"), model_peak_rpm=model_peak,
            extra=extra))
    return out


def summary_markdown(run: dict, comparisons: list[CriticalComparison],
                     predictions: CampbellResult, images: dict[str, str]) -> str:
    lines = [f"# Rig run {run['name']}", "",
             f"- schedule: `{run['schedule']}`, model: `{run['model']}`, rotor config: "
             f"`{run['rotor_config']}`",
             f"- sim time {run['sim_time_s']:.1f} s in {run['wall_time_s']:.1f} s wall "
             f"({run['sim_time_s'] / max(run['wall_time_s'], 1e-9):.1f}x real time)",
             f"- bag: `{run['bag']}`", f"- Rerun recording: `{run['rrd']}`", ""]
    if run.get("partial"):
        lines[2:2] = [f"**Partial run: {run['partial']}.** What follows is what was "
                      "recorded until then.", ""]
    lines += ["## Critical speeds: measured (analyzer, sweep-corrected) vs model (Campbell, "
              "the whirl the unbalance drives)", ""]
    lines += critical_table_markdown(comparisons)
    fwd = predictions.critical("LP", "forward")[:2]
    # Table 1 is the paper's co-rotating engine: its rotor (D1..D4), HP turning forward.
    if set(predictions.system.discs) == {"D1", "D2", "D3", "D4"} and \
            bool(np.all(predictions.hp_speeds >= 0)):
        lines += ["", "## Table 1 of the paper (1×LP, forward whirl, HP at the speed ratio)",
                  "", "| critical | paper r/min | model r/min |", "|---|---|---|"]
        for i, paper in enumerate(TABLE_1_RPM):
            model = f"{fwd[i].lp_rpm:.1f}" if i < len(fwd) else "—"
            lines.append(f"| {i + 1} | {paper:.0f} | {model} |")
    lines += ["", ("Speeds are the order's own shaft speed; one row per probe plane, x / y "
              "where they differ. The model critical is the crossing of the order's line in "
              "the Campbell diagram by a mode of the whirl its unbalance drives (forward; "
              "backward for a counter-rotating HP), its mode named; the model peak is where "
              "the model's steady-state unbalance response at that probe peaks (with damping "
              "and neighbouring modes it differs from the crossing by probe). A run-up crosses "
              "a resonance at a finite rate, so its raw peak lies above the steady-state one "
              "(0.3-0.8 % at 100 r/min/s on the default rotor); the measured speed is the "
              "sweep-corrected estimate (a one-mode fit of the swept response, ± its 1-sigma; "
              "docs/analysis.md). AF is the API 684 half-power amplification factor."), ""]
    for title, rel in images.items():
        lines += [f"## {title}", "", f"![{title}]({rel})", ""]
    return "\n".join(lines)


def group_by_plane(comparisons: list[CriticalComparison]) -> list[list[CriticalComparison]]:
    """The comparisons as rows: x and y of one probe plane at one resonance (same order,
    same Campbell crossing) together, x first; rows by order, then speed, then plane."""
    groups: dict[tuple, list[CriticalComparison]] = {}
    for c in comparisons:
        key = (c.order, c.station, c.predicted_rpm if c.predicted_rpm is not None
               else round(c.measured_rpm, -1))
        groups.setdefault(key, []).append(c)
    rows = [sorted(g, key=lambda c: c.direction) for g in groups.values()]
    return sorted(rows, key=lambda g: (g[0].order, min(c.measured_rpm for c in g),
                                       g[0].station))


def _pair(values: list[str]) -> str:
    """'a' if the plane's values agree as printed, else 'a / b'."""
    return values[0] if len(set(values)) == 1 else " / ".join(values)


def critical_row(group: list[CriticalComparison]) -> dict[str, str]:
    """One probe plane's row, as printed text."""
    def fmt(value, spec, none="—"):
        return none if value is None else format(value, spec)
    c0 = group[0]
    return {
        "order": c0.order, "probe": c0.station if len(group) > 1 else c0.probe,
        "measured": _pair([fmt(c.measured_rpm, ".1f") for c in group]),
        "std": _pair([fmt(c.measured_rpm_std, ".1f") for c in group]),
        "runup": _pair([fmt(c.runup_peak_rpm, ".1f") for c in group]),
        "critical": fmt(c0.predicted_rpm, ".1f"),
        "error": _pair([fmt(c.error_pct, "+.2f") for c in group]),
        "peak": _pair([fmt(c.model_peak_rpm, ".1f") for c in group]),
        "peak_error": _pair([fmt(c.error_vs_model_peak_pct, "+.2f") for c in group]),
        "af": _pair([fmt(c.amplification_factor, ".1f") for c in group]),
        "mode": c0.mode or "—",
    }


def critical_table_markdown(comparisons: list[CriticalComparison]) -> list[str]:
    lines = [("| order | probe (x / y) | mode (model) | measured r/min | ± r/min (1σ) | "
              "run-up peak r/min | model critical r/min | error % | model peak at probe "
              "r/min | error % | AF |"), "|---|---|---|---|---|---|---|---|---|---|---|"]
    for g in group_by_plane(comparisons):
        r = critical_row(g)
        lines.append(f"| {r['order']} | {r['probe']} | {r['mode']} | {r['measured']} | "
                     f"{r['std']} | {r['runup']} | {r['critical']} | {r['error']} | "
                     f"{r['peak']} | {r['peak_error']} | {r['af']} |")
    return lines


def critical_table_text(comparisons: list[CriticalComparison]) -> list[str]:
    """What `rig run` prints: the same rows as summary.md, aligned."""
    cols = [("order", "order", 5), ("probe", "probe", 5), ("measured", "measured", 15),
            ("std", "±1σ", 9), ("runup", "run-up peak", 15), ("critical", "critical", 9),
            ("error", "error %", 13), ("peak", "model peak", 15),
            ("peak_error", "error %", 13), ("mode", "mode", 0)]
    head = " ".join(f"{t:>{w}}" if w else t for _, t, w in cols)
    lines = [head]
    for g in group_by_plane(comparisons):
        r = critical_row(g)
        lines.append(" ".join(f"{r[k]:>{w}}" if w else r[k] for k, _, w in cols))
    return lines


def write_json(path: Path, data: dict) -> None:
    path.write_text(json.dumps(data, indent=1, default=float) + "\n")
