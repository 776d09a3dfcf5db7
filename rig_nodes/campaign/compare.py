"""`rig compare A B ...`: Bode and polar overlays and a table of critical speeds.

Each input is one of
- a bag (a folder with metadata.yaml or an .mcap file): analysed by the offline
  order tracker (rig_nodes.analysis.bag_analysis), its critical speeds measured;
- a report folder of `rig run` / `rig analyze` (its summary.json names the bag);
- a campaign case ``DIR#N`` (DIR the campaign's output folder, N the case index):
  a run case's kept bag, or a model case's steady-state unbalance response and
  Campbell critical speeds, computed from the case's rotor config.

The curves are the 1x orders at one probe channel (default: the channel with the
largest 1x amplitude of the first input), amplitude 0-pk in um against the
order's shaft speed and the Bently phase lag; measured curves keep only their
unflagged estimates.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rig_nodes import validation as v
from rig_nodes.errors import RigError

MAX_INPUTS = 12
ORDERS = ("1xLP", "1xHP")
MODEL_SPEEDS = 600


@dataclass
class Curve:
    order: str
    channel: str
    rpm: np.ndarray               # r/min of the order's shaft
    amplitude_um: np.ndarray      # complex 0-pk, um


@dataclass
class Source:
    label: str
    kind: str                     # "bag" or "model"
    curves: list[Curve]
    critical_speeds: list[dict] = field(default_factory=list)  # order, rpm, probe, af, source

    def curve(self, order: str, channel: str) -> Curve | None:
        return next((c for c in self.curves if c.order == order and c.channel == channel), None)


def _bag_source(label: str, bag: Path) -> Source:
    import warnings

    from rig_nodes.analysis.bag_analysis import analyze_bag, one_per_resonance
    from rig_nodes.analysis.bode import bode_curves
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        analysis = analyze_bag(str(bag), None, orders=list(ORDERS), plots=False)
    curves = []
    for cv in bode_curves(analysis.result):
        good = cv.quality == 0
        scale = 1.0 if analysis.result.unit == "um" else 1e6
        curves.append(Curve(cv.order.name, cv.channel, cv.speed_rpm[good],
                            cv.amplitude[good] * scale))
    crits = []
    for order in ORDERS:
        for c in sorted(one_per_resonance([c for c in analysis.critical_speeds
                                           if c.order == order]), key=lambda c: c.rpm):
            crits.append({"order": order, "rpm": c.rpm, "probe": c.probe,
                          "amplification_factor": c.amplification_factor,
                          "source": "measured (bag)"})
    return Source(label, "bag", curves, crits)


def _model_source(label: str, cfg, model: str, lp_max_rpm: float) -> Source:
    from rig_nodes.model.campbell import campbell
    from rig_nodes.model.modal import RAD_S_PER_RPM
    from rig_nodes.model.registry import build_model
    from rig_nodes.model.unbalance import default_unbalances, unbalance_response
    system = build_model(model, cfg)
    lp = np.linspace(lp_max_rpm / MODEL_SPEEDS, lp_max_rpm, MODEL_SPEEDS)
    resp = unbalance_response(system, default_unbalances(cfg), lp * RAD_S_PER_RPM)
    curves = []
    for order in ORDERS:
        rpm = resp.lp_rpm if order == "1xLP" else resp.hp_rpm
        z = resp.probes(order) * 1e6
        for i, name in enumerate(resp.probe_names()):
            curves.append(Curve(order, name, np.asarray(rpm), z[:, i]))
    cb = campbell(system, np.linspace(0.0, lp_max_rpm, 200) * RAD_S_PER_RPM, n_modes=8)
    crits = [{"order": f"1x{c.excitation}",
              "rpm": c.lp_rpm if c.excitation == "LP" else c.hp_rpm, "probe": "",
              "amplification_factor": None, "source": f"model ({c.mode})"}
             for c in cb.critical_speeds if c.whirl == "forward" and c.order == 1]
    return Source(label, "model", curves, crits)


def resolve_input(text: str) -> Source:
    if not isinstance(text, str) or not text or len(text) > 1000:
        raise v.fail("input", text, "must be a bag, a report folder or DIR#CASE")
    if "#" in text:
        return _campaign_case(text)
    p = Path(text)
    if not p.exists():
        raise v.fail("input", text, "no such bag, report folder or campaign case (DIR#N)")
    if p.is_file() and p.suffix == ".mcap" or (p / "metadata.yaml").is_file() \
            or (p.is_dir() and any(p.glob("*.mcap"))):
        return _bag_source(p.name, p)
    summary = p / "summary.json"
    if summary.is_file():
        try:
            bag = json.loads(summary.read_text()).get("bag")
        except ValueError:
            bag = None
        if bag and Path(bag).exists():
            return _bag_source(p.name, Path(bag))
        raise v.fail("input", text, f"its summary.json names no bag that exists here ({bag!r})")
    raise v.fail("input", text, "is neither a bag, a report folder with summary.json, nor a "
                                "campaign case DIR#N")


def _campaign_case(text: str) -> Source:
    from rig_nodes.campaign import params as P
    from rig_nodes.campaign.spec import load_campaign
    from rig_nodes.campaign.store import MANIFEST, CampaignStore
    folder, _, index_text = text.rpartition("#")
    manifest = Path(folder) / MANIFEST
    if not manifest.is_file():
        raise v.fail("input", text, f"{folder} is not a campaign output folder (no {MANIFEST})")
    if not index_text.isdigit():
        raise v.fail("input", text, "the case must be its index, e.g. reports/campaigns/x#3")
    index = int(index_text)
    try:
        info = json.loads(manifest.read_text())
    except ValueError:
        raise v.fail("input", text, f"{MANIFEST} is not JSON") from None
    rows = {e["row"].get("case"): e["row"] for e in CampaignStore(folder).read_journal()}
    row = rows.get(index)
    if row is None:
        raise v.fail("input", text, f"no finished case {index} (cases 0.."
                                    f"{info.get('cases', 0) - 1}; finished: {len(rows)})")
    label = f"{info.get('name')} case {index}"
    if info.get("kind") == "run":
        if not row.get("bag"):
            raise v.fail("input", text, "this run case kept no bag (set base.keep_bags: true)")
        if not Path(row["bag"]).exists():
            raise v.fail("input", text, f"its bag {row['bag']} is not on this machine (bags stay "
                                        "on the worker that ran the case)")
        return _bag_source(label, Path(row["bag"]))
    campaign = load_campaign(info["source"])
    if campaign.fingerprint != info.get("fingerprint"):
        raise v.fail("input", text, f"the campaign file {info['source']} has changed since the "
                                    "campaign ran; cannot rebuild the case's config")
    case = campaign.cases[index]
    cfg = P.rotor_config(P.with_values(campaign.base.rotor_raw, campaign.case_values(case)),
                         label)
    return _model_source(label, cfg, campaign.base.model, campaign.base.lp_max_rpm)


def strongest_channel(source: Source) -> str:
    best, name = -1.0, source.curves[0].channel
    for c in source.curves:
        if len(c.amplitude_um) and np.abs(c.amplitude_um).max() > best:
            best, name = float(np.abs(c.amplitude_um).max()), c.channel
    return name


def compare(inputs: list[str], out_dir: Path, probe: str | None = None) -> dict:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    if not 2 <= len(inputs) <= MAX_INPUTS:
        raise v.fail("inputs", f"{len(inputs)} given", f"compare 2..{MAX_INPUTS} inputs")
    sources = [resolve_input(t) for t in inputs]
    channel = probe or strongest_channel(sources[0])
    for s in sources:
        if not any(c.channel == channel for c in s.curves):
            have = sorted({c.channel for c in s.curves})
            raise v.fail("--probe", channel, f"{s.label} has no such channel (it has "
                                             f"{', '.join(have)})")
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise RigError(f"--out {str(out_dir)!r}: cannot be created ({exc.strerror})") from None
    files = {}
    for order in ORDERS:
        fig, (ax_a, ax_p) = plt.subplots(2, 1, sharex=True, figsize=(9, 6))
        fig_p = plt.figure(figsize=(6, 6))
        ax_polar = fig_p.add_subplot(projection="polar")
        for s in sources:
            c = s.curve(order, channel)
            if c is None or not len(c.rpm):
                continue
            style = "-" if s.kind == "bag" else "--"
            ax_a.plot(c.rpm, np.abs(c.amplitude_um), style, lw=1, label=s.label)
            lag = np.mod(-np.degrees(np.angle(c.amplitude_um)), 360.0)
            ax_p.plot(c.rpm, lag, style, lw=1)
            # polar: Bently convention, lag clockwise from the top
            ax_polar.plot(np.radians(-lag), np.abs(c.amplitude_um), style, lw=1, label=s.label)
            for cs in s.critical_speeds:
                if cs["order"] == order:
                    ax_a.axvline(cs["rpm"], color=ax_a.lines[-1].get_color(), lw=0.6, ls=":")
        ax_a.set_ylabel(f"{order} at {channel}, um 0-pk")
        ax_p.set_ylabel("phase lag, deg")
        ax_p.set_xlabel(f"{order[2:]} speed, r/min")
        ax_a.legend(fontsize=7)
        ax_a.grid(alpha=0.3)
        ax_p.grid(alpha=0.3)
        fig.suptitle(f"Bode {order}, {channel} (solid: measured, dashed: model)")
        fig.tight_layout()
        files[f"bode_{order}"] = out_dir / f"bode_{order}.png"
        fig.savefig(files[f"bode_{order}"], dpi=100)
        ax_polar.set_theta_zero_location("N")
        ax_polar.set_title(f"polar {order}, {channel} (um 0-pk, Bently lag)")
        ax_polar.legend(fontsize=7, loc="lower left")
        files[f"polar_{order}"] = out_dir / f"polar_{order}.png"
        fig_p.savefig(files[f"polar_{order}"], dpi=100)
        plt.close(fig)
        plt.close(fig_p)
    table = [{"input": s.label, **cs} for s in sources for cs in s.critical_speeds]
    peaks = []
    for s in sources:
        for order in ORDERS:
            c = s.curve(order, channel)
            if c is not None and len(c.rpm):
                k = int(np.argmax(np.abs(c.amplitude_um)))
                peaks.append({"input": s.label, "order": order, "probe": channel,
                              "peak_um_0pk": float(abs(c.amplitude_um[k])),
                              "peak_um_pkpk": float(2 * abs(c.amplitude_um[k])),
                              "at_rpm": float(c.rpm[k])})
    data = {"inputs": [s.label for s in sources], "probe": channel, "critical_speeds": table,
            "peaks": peaks, "files": {k: str(p) for k, p in files.items()}}
    (out_dir / "compare.json").write_text(json.dumps(_finite(data), indent=1) + "\n")
    return data


def table_text(data: dict) -> str:
    lines = [f"critical speeds ({', '.join(data['inputs'])}); r/min of the order's shaft",
             f"{'input':30} {'order':6} {'r/min':>8} {'AF':>6} {'probe':8} source"]
    for c in data["critical_speeds"]:
        af = c.get("amplification_factor")
        lines.append(f"{c['input'][:30]:30} {c['order']:6} {c['rpm']:8.1f} "
                     f"{'-' if af is None else format(af, '.2f'):>6} {c['probe'] or '-':8} "
                     f"{c['source']}")
    lines.append(f"peaks at {data['probe']} (um 0-pk / pk-pk):")
    for p in data["peaks"]:
        lines.append(f"  {p['input'][:30]:30} {p['order']:6} {p['peak_um_0pk']:9.3f} "
                     f"{p['peak_um_pkpk']:9.3f} at {p['at_rpm']:.0f} r/min")
    lines.append("plots: " + ", ".join(Path(f).name for f in data["files"].values()))
    return "\n".join(lines)


def _finite(x):
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _finite(val) for k, val in x.items()}
    if isinstance(x, list):
        return [_finite(val) for val in x]
    return x
