"""The report of a rig run: measured critical speeds next to the model's.

The analyzer finds a critical speed as the peak of a 1× order's Bode curve at
a probe (with its phase change and amplification factor). The model predicts
it as the crossing of the order's excitation line with a forward-whirl branch
of the Campbell diagram (for the default model and 1×LP these are the paper's
Table 1, 3528 and 4524 r/min). Each measured critical is paired with the
nearest forward crossing of the same excitation, compared in the order's own
shaft speed (LP r/min for 1×LP, HP r/min for 1×HP).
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
    measured_rpm: float       # speed of the order's shaft at the Bode peak
    predicted_rpm: float | None          # Campbell: forward crossing of the order's line
    mode: str = ""            # character of the predicted mode
    amplification_factor: float | None = None
    model_peak_rpm: float | None = None  # peak of the model's steady-state response at the probe
    extra: dict = field(default_factory=dict)

    @property
    def error_pct(self) -> float | None:
        if self.predicted_rpm is None:
            return None
        return 100.0 * (self.measured_rpm / self.predicted_rpm - 1.0)

    def to_dict(self) -> dict:
        peak_err = (None if self.model_peak_rpm is None
                    else 100.0 * (self.measured_rpm / self.model_peak_rpm - 1.0))
        return {"order": self.order, "probe": self.probe, "measured_rpm": self.measured_rpm,
                "predicted_rpm": self.predicted_rpm, "error_pct": self.error_pct,
                "model_peak_rpm": self.model_peak_rpm, "error_vs_model_peak_pct": peak_err,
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
    """Pair each measured 1× critical with the nearest forward crossing of its line
    (and with the nearest steady-state response peak at its probe, if given)."""
    out = []
    for m in measured:
        order = m["order"]
        shaft = order.split("x", 1)[1]                    # "LP" or "HP"
        harmonic = int(order.split("x", 1)[0])
        # The crossings an unbalance of that shaft drives: forward ones, backward ones
        # for a counter-rotating HP spool (docs/conventions.md); speeds compared unsigned.
        crossings = [c for c in predictions.critical_speeds if c.excitation == shaft
                     and c.order == harmonic and c.unbalance_resonance]
        key = "lp_rpm" if shaft == "LP" else "hp_rpm"
        best = min(crossings, key=lambda c: abs(abs(getattr(c, key)) - abs(m["rpm"])),
                   default=None)
        extra = {k: m[k] for k in ("peak_amplitude_pkpk", "unit", "phase_change_deg",
                                   "separation_margin_pct", "required_margin_pct", "flags")
                 if k in m}
        candidates = (peaks or {}).get((order, m["probe"]), np.array([]))
        model_peak = (float(candidates[np.argmin(np.abs(candidates - m["rpm"]))])
                      if len(candidates) else None)
        out.append(CriticalComparison(
            order=order, probe=m["probe"], measured_rpm=float(m["rpm"]),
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
    lines += [
             "## Critical speeds: measured (analyzer, Bode peak) vs model (Campbell, the whirl "
             "the unbalance drives)",
             "", "| order | probe | measured r/min | model critical r/min | error % | model "
             "peak at probe r/min | error % | AF | mode (model) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for c in sorted(comparisons, key=lambda c: (c.order, c.measured_rpm, c.probe)):
        d = c.to_dict()
        pred = "—" if c.predicted_rpm is None else f"{c.predicted_rpm:.1f}"
        err = "—" if c.error_pct is None else f"{c.error_pct:+.2f}"
        peak = "—" if c.model_peak_rpm is None else f"{c.model_peak_rpm:.1f}"
        perr = ("—" if d["error_vs_model_peak_pct"] is None
                else f"{d['error_vs_model_peak_pct']:+.2f}")
        af = "—" if c.amplification_factor is None else f"{c.amplification_factor:.1f}"
        lines.append(f"| {c.order} | {c.probe} | {c.measured_rpm:.1f} | {pred} | {err} | "
                     f"{peak} | {perr} | {af} | {c.mode} |")
    fwd = predictions.critical("LP", "forward")[:2]
    # Table 1 is the paper's co-rotating engine: its rotor (D1..D4), HP turning forward.
    if set(predictions.system.discs) == {"D1", "D2", "D3", "D4"} and \
            bool(np.all(predictions.hp_speeds >= 0)):
        lines += ["", "## Table 1 of the paper (1×LP, forward whirl, HP at the speed ratio)",
                  "", "| critical | paper r/min | model r/min |", "|---|---|---|"]
        for i, paper in enumerate(TABLE_1_RPM):
            model = f"{fwd[i].lp_rpm:.1f}" if i < len(fwd) else "—"
            lines.append(f"| {i + 1} | {paper:.0f} | {model} |")
    lines += ["", "Speeds are the order's own shaft speed. The model critical is the "
              "crossing of the order's line in the Campbell diagram by a mode of the whirl "
              "its unbalance drives (forward; backward for a counter-rotating HP); the model "
              "peak is where the model's steady-state unbalance response at that probe peaks "
              "(with damping and neighbouring modes it differs from the crossing by probe). A "
              "run-up crosses a resonance at a finite rate, so its measured peak lies a little "
              "above the steady-state one (0.2-0.8 % at 100 r/min/s on the default rotor). AF "
              "is the API 684 half-power amplification factor.", ""]
    for title, rel in images.items():
        lines += [f"## {title}", "", f"![{title}]({rel})", ""]
    return "\n".join(lines)


def write_json(path: Path, data: dict) -> None:
    path.write_text(json.dumps(data, indent=1, default=float) + "\n")
