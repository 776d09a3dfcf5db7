"""One campaign case, run on a worker: a task (plain data) in, a dataset row (plain data) out.

`run_case` never raises for a problem of the case itself: a config the model
refuses, a diverging simulation, an analysis that finds nothing all become a
row with ``status = "failed"`` and the error's first line, so one bad case
does not stop the campaign.

Model cases (frequency domain, milliseconds): the Campbell diagram's forward
critical speeds per order with their mode characters (rig_nodes.model.campbell),
the standstill natural frequencies, and the steady-state unbalance response's
peak per order and probe (rig_nodes.model.unbalance).

Run cases (time domain): the ROS-free simulator (rig_nodes.run.offline) writes a
bag, the offline analyzer (rig_nodes.analysis.bag_analysis) reads it: measured
critical speeds with AF and separation margin, peak amplitudes per order and
probe, and the case's fault labels. The bag is deleted unless kept.

Columns: parameters ``param.<name>``, labels ``label.<name>``, metrics as named
below; amplitudes in um, 0-pk (the `_um_0pk` suffix), speeds in LP or HP r/min of
the order's shaft (`_rpm`).
"""

from __future__ import annotations

import math
import os
import shutil
import socket
import tempfile
import time
import traceback
from pathlib import Path
from typing import Any

MAX_CRITICALS_PER_ORDER = 4        # columns per order: the first four resonances
STANDSTILL_MODES = 3               # forward modes at standstill reported
ERROR_CHARS = 400


def run_case(task: dict, base_raw: dict) -> dict:
    """Worker entry point (must stay a plain top-level function: Dask pickles it)."""
    start = time.perf_counter()
    row: dict[str, Any] = {"case": task["index"], "name": task["name"], "seed": task["seed"],
                           "status": "succeeded", "error": "", "bag": "",
                           "worker": f"{socket.gethostname()}:{os.getpid()}"}
    row.update({f"param.{k}": float(x) for k, x in task["values"].items()})
    row.update({f"label.{k}": x for k, x in task.get("labels", {}).items()})
    if task["kind"] == "run":
        from rig_nodes.campaign.faults import fault_columns
        row.update(fault_columns(task["faults"]))
    try:
        from rig_nodes.campaign import params as P
        raw = P.with_values(base_raw, {tuple(k): x for k, x in task["set"]})
        cfg = P.rotor_config(raw, f"case {task['index']}")
        if task["kind"] == "model":
            row.update(model_metrics(cfg, task))
        else:
            row.update(run_metrics(raw, task))
    except (Exception, SystemExit) as exc:   # noqa: BLE001 - any failure of a case is its row
        row["status"] = "failed"
        row["error"] = _one_line(exc)
    row["wall_time_s"] = time.perf_counter() - start
    return row


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
    if not text or not isinstance(exc, ValueError):
        # not a RigError-style message: say where it came from
        frame = traceback.extract_tb(exc.__traceback__)[-1:] if exc.__traceback__ else []
        at = f" at {Path(frame[0].filename).name}:{frame[0].lineno}" if frame else ""
        text = f"{type(exc).__name__}{at}: {text}"
    return text[:ERROR_CHARS]


# --------------------------------------------------------------------------- model cases

def model_metrics(cfg, task: dict) -> dict[str, Any]:
    import numpy as np

    from rig_nodes.model.campbell import campbell
    from rig_nodes.model.modal import RAD_S_PER_RPM, modal_analysis
    from rig_nodes.model.registry import build_model
    from rig_nodes.model.unbalance import default_unbalances, unbalance_response
    system = build_model(task["model"], cfg)
    lp_max, n = task["lp_max_rpm"], task["sweep_speeds"]
    out: dict[str, Any] = {}
    cb = campbell(system, np.linspace(0.0, lp_max, n) * RAD_S_PER_RPM, n_modes=8,
                  excitations=(("LP", 1), ("HP", 1)))
    for source in ("LP", "HP"):
        crits = sorted(cb.critical(source, "forward", 1), key=lambda c: c.lp_rpm)
        order = f"1x{source}"
        out[f"crit_{order}_count"] = len(crits)
        for k in range(MAX_CRITICALS_PER_ORDER):
            c = crits[k] if k < len(crits) else None
            pre = f"crit_{order}_{k + 1}"
            out[f"{pre}_rpm"] = c.lp_rpm if c else math.nan          # LP r/min of the sweep
            out[f"{pre}_hz"] = c.frequency_hz if c else math.nan
            out[f"{pre}_zeta"] = c.damping_ratio if c else math.nan
            out[f"{pre}_mode"] = c.mode if c else ""
    modes = [m for m in modal_analysis(system, 0.0).modes if m.whirl == "forward"]
    for k in range(STANDSTILL_MODES):
        m = modes[k] if k < len(modes) else None
        out[f"mode_{k + 1}_hz"] = m.frequency_hz if m else math.nan
        out[f"mode_{k + 1}_character"] = m.character if m else ""
    speeds = np.linspace(lp_max / n, lp_max, 2 * n) * RAD_S_PER_RPM
    resp = unbalance_response(system, default_unbalances(cfg), speeds)
    for order in ("1xLP", "1xHP"):
        z = np.abs(resp.probes(order)) * 1e6                        # um 0-pk
        for i, name in enumerate(resp.probe_names()):
            k = int(np.argmax(z[:, i]))
            out[f"peak_{order}_{name}_um_0pk"] = float(z[k, i])
            out[f"peak_{order}_{name}_rpm"] = float(resp.lp_rpm[k])
    return out


# ----------------------------------------------------------------------------- run cases

def run_metrics(raw: dict, task: dict) -> dict[str, Any]:
    import yaml

    from rig_nodes.analysis.bag_analysis import analyze_bag, one_per_resonance
    from rig_nodes.campaign.faults import fault_specs
    from rig_nodes.run.offline import SimulateRequest, simulate
    keep = task["keep_bag"]
    work = Path(tempfile.mkdtemp(prefix=f"rig-case-{task['index']}-"))
    try:
        rotor_file = work / "rotor.yaml"
        rotor_file.write_text(yaml.safe_dump(raw, sort_keys=False))
        schedule_file = work / f"{task['schedule_name']}.yaml"
        schedule_file.write_text(task["schedule_text"])
        bag_dir = Path(task["bag_dir"]) if keep else work / "bag"
        if keep:
            bag_dir.parent.mkdir(parents=True, exist_ok=True)
            if bag_dir.exists():          # a case re-run on --resume: its old bag goes
                shutil.rmtree(bag_dir)
        request = SimulateRequest(rotor_config=str(rotor_file), model=task["model"],
                                  schedule=str(schedule_file), duration_s=task["duration_s"],
                                  seed=task["seed"], faults=fault_specs(task["faults"]),
                                  bag_dir=str(bag_dir))
        sim = simulate(request)
        out: dict[str, Any] = {"sim_time_s": float(sim.sim_time_s),
                               "sim_wall_time_s": float(sim.wall_time_s)}
        ranges = task.get("operating_range_rpm")
        analysis = analyze_bag(str(sim.bag), None, orders=list(task["orders"]), plots=False,
                               operating_range_rpm=ranges,
                               schedule=None if ranges else str(schedule_file))
        out["analysis_warnings"] = len(analysis.warnings)
        for order in [o.name for o in analysis.result.orders if o.harmonic == 1]:
            crits = sorted(one_per_resonance([c for c in analysis.critical_speeds
                                              if c.order == order]), key=lambda c: c.rpm)
            out[f"measured_{order}_count"] = len(crits)
            for k in range(MAX_CRITICALS_PER_ORDER):
                c = crits[k] if k < len(crits) else None
                pre = f"measured_{order}_{k + 1}"
                out[f"{pre}_rpm"] = c.rpm if c else math.nan
                out[f"{pre}_af"] = c.amplification_factor if c else math.nan
                margin = c.separation_margin_pct if c else None
                out[f"{pre}_margin_pct"] = math.nan if margin is None else margin
                out[f"{pre}_probe"] = c.probe if c else ""
        out.update(order_peaks(analysis.result))
        if keep:
            out["bag"] = str(sim.bag)
        return out
    finally:
        shutil.rmtree(work, ignore_errors=True)


def order_peaks(result) -> dict[str, float]:
    """Per tracked order and probe, from the unflagged estimates: the largest amplitude
    (`peak_<order>_<probe>_um_0pk`, and the speed of the order's shaft there, `_rpm`) and
    the median amplitude over the second half of the record (`level_..._um_0pk`: the
    steady level of a dwell, after the start from standstill). The level keeps LOW_SNR
    estimates: an order at the noise floor (no 2x on a healthy rotor) has a level of the
    noise's size, not none, which is what a diagnosis compares against. NaN where nothing
    is left."""
    import numpy as np

    from rig_nodes.analysis.bode import bode_curves
    from rig_nodes.analysis.quality import Quality
    out = {}
    edges = np.uint8(Quality.SETTLING | Quality.DROPPED_INPUT)
    scale = 1.0 if result.unit == "um" else 1e6
    times = result.times
    late = times >= times[0] + 0.5 * (times[-1] - times[0]) if len(times) else times
    for cv in bode_curves(result, orders=list(result.orders)):
        good = cv.quality == 0
        key = f"{cv.order.name}_{cv.channel}"
        amp = np.abs(cv.amplitude) * scale
        if good.any():
            k = int(np.argmax(np.where(good, amp, -1.0)))
            out[f"peak_{key}_um_0pk"], out[f"peak_{key}_rpm"] = float(amp[k]), \
                float(cv.speed_rpm[k])
        else:
            out[f"peak_{key}_um_0pk"], out[f"peak_{key}_rpm"] = math.nan, math.nan
        steady = ((cv.quality & edges) == 0) & late
        out[f"level_{key}_um_0pk"] = float(np.median(amp[steady])) if steady.any() \
            else math.nan
    return out
