"""summary.md of a campaign, with plots that fit its design.

- grid: the critical speeds (model: Campbell crossings; run: measured) against
  the first grid parameter, one line per critical speed (and per value of a
  second axis), the base config's value marked; for the default rotor, Table 1's
  3528 and 4524 r/min at the default value;
- random draws and Latin hypercube: a histogram of each headline metric and a
  scatter of it against each parameter, with mean, standard deviation and the
  5 % / 95 % quantiles;
- an explicit list: a table of labels and features, one row per case (fault kind,
  labels, critical speeds, 1x/2x peaks), ready for a confusion matrix.

Failed cases are listed with their errors in every summary.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from rig_nodes.campaign import params as P

SUMMARY = "summary.md"
TABLE1_RPM = (3528.0, 4524.0)      # paper, Table 1: the first two 1xLP critical speeds
MAX_TABLE_ROWS = 200
MAX_SECOND_AXIS_LINES = 8


def headline_metrics(kind: str, rows: list[dict]) -> list[str]:
    """The metrics a summary plots: critical speeds first, then the largest 1x peaks."""
    keys: list[str] = []
    for r in rows:
        for k in r:
            if k not in keys:
                keys.append(k)
    prefix = "crit_" if kind == "model" else "measured_"
    crit = [k for k in keys if k.startswith(prefix) and k.endswith("_rpm")
            and _has_values(rows, k)]
    crit.sort(key=lambda k: (0 if "1xLP" in k else 1, k))
    return crit


def max_peak(row: dict, order: str, what: str = "peak") -> float:
    vals = [x for k, x in row.items() if k.startswith(f"{what}_{order}_")
            and k.endswith("_um_0pk") and isinstance(x, (int, float)) and math.isfinite(x)]
    return max(vals) if vals else math.nan


def _has_values(rows: list[dict], key: str) -> bool:
    return any(isinstance(r.get(key), (int, float)) and math.isfinite(r[key]) for r in rows)


def _col(rows: list[dict], key: str) -> np.ndarray:
    return np.array([float(r[key]) if isinstance(r.get(key), (int, float)) else math.nan
                     for r in rows])


def _label(metric: str) -> str:
    parts = metric.split("_")
    if parts[0] in ("crit", "measured") and len(parts) >= 4:
        if parts[0] == "crit":      # Campbell crossings: read on the sweep's LP speed
            return f"critical speed {parts[2]} of {parts[1]} (LP r/min)"
        # measured: in r/min of the order's shaft (bag_analysis.py)
        return f"measured critical speed {parts[2]} of {parts[1]} ({parts[1][2:]} r/min)"
    return metric


def write_summary(campaign, rows: list[dict], out: Path, result=None) -> dict[str, Path]:
    import matplotlib
    matplotlib.use("Agg")
    rows = sorted(rows, key=lambda r: r["case"])
    ok = [r for r in rows if r.get("status") == "succeeded"]
    files: dict[str, Path] = {}
    lines = [f"# Campaign {campaign.name}", ""]
    if campaign.description:
        lines += [campaign.description, ""]
    lines += [(f"- kind: {campaign.kind} cases, model {campaign.base.model}, design "
               f"{campaign.design}, campaign seed {campaign.seed}"),
              f"- rotor config: {campaign.base.rotor}"]
    if campaign.kind == "run":
        lines.append(f"- schedule: {campaign.base.schedule}")
    lines.append(f"- cases: {len(campaign.cases)}; finished {len(rows)}: {len(ok)} succeeded, "
                 f"{len(rows) - len(ok)} failed")
    if result is not None:
        lines.append(f"- engine: {result.engine}, {result.workers} workers, "
                     f"{result.wall_time_s:.1f} s wall time"
                     + (" (interrupted)" if result.interrupted else ""))
    lines.append("- dataset: dataset.parquet (one row per case; amplitudes um 0-pk, speeds "
                 "r/min)")
    lines.append("")
    if ok and campaign.design == "grid":
        lines += _grid_section(campaign, ok, out, files)
    elif ok and campaign.design in ("random", "latin_hypercube"):
        lines += _sampling_section(campaign, ok, out, files)
    elif ok:
        lines += _list_section(campaign, ok)
    failed = [r for r in rows if r.get("status") != "succeeded"]
    if failed:
        lines += ["## Failed cases", "", "| case | name | error |", "|---|---|---|"]
        for r in failed[:MAX_TABLE_ROWS]:
            lines.append(f"| {r['case']} | {r.get('name', '')} | "
                         f"{str(r.get('error', '')).replace('|', '/')} |")
        lines.append("")
    path = out / SUMMARY
    path.write_text("\n".join(lines) + "\n")
    files["summary"] = path
    return files


def _fmt(x: Any) -> str:
    if x is None:                  # an empty value (NaN in the journal is null)
        return "-"
    if isinstance(x, float):
        return "-" if not math.isfinite(x) else f"{x:.4g}"
    return str(x)


def _base_value(campaign, param) -> float | None:
    try:
        return float(P.get_value(campaign.base.rotor_raw, param.keys[0]))
    except (KeyError, IndexError, TypeError, ValueError):
        return None


def _grid_section(campaign, rows, out: Path, files) -> list[str]:
    import matplotlib.pyplot as plt
    first = campaign.parameters[0]
    pcol = f"param.{first.name}"
    metrics = headline_metrics(campaign.kind, rows)
    lines = [f"## Critical speeds against {first.name}", ""]
    others = campaign.parameters[1:2]
    groups: list[tuple[str, list[dict]]] = [("", rows)]
    if others:
        o = others[0]
        vals = sorted({r[f"param.{o.name}"] for r in rows})[:MAX_SECOND_AXIS_LINES]
        groups = [(f", {o.name} = {x:.4g}", [r for r in rows if r[f"param.{o.name}"] == x])
                  for x in vals]
    base = _base_value(campaign, first)
    fig, ax = plt.subplots(figsize=(8, 5))
    for metric in metrics:
        for tag, group in groups:
            group = sorted(group, key=lambda r: r[pcol])
            ax.plot(_col(group, pcol), _col(group, metric), "o-" if "1xLP" in metric else "s--",
                    ms=3,
                    label=_label(metric) + tag)
    if first.scale == "log":
        ax.set_xscale("log")
    if base is not None:
        ax.axvline(base, color="0.5", ls="--", lw=1, label=f"base config {base:.4g} {first.unit}")
        if _is_default_rotor(campaign) and campaign.kind == "model":
            ax.plot([base] * 2, TABLE1_RPM, "k*", ms=10, label="paper Table 1 (3528, 4524)")
    ax.set_xlabel(f"{first.name} ({first.unit})")
    ax.set_ylabel("speed, r/min (shaft: see legend)")
    ax.set_title(f"{campaign.name}: critical speeds")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    png = out / "critical_speeds.png"
    fig.savefig(png, dpi=110)
    plt.close(fig)
    files["critical_speeds_plot"] = png
    lines += [f"![critical speeds]({png.name})", ""]
    if base is not None and metrics and not others:
        lines += _moves(campaign, rows, first, pcol, metrics, base)
    shown = metrics[:6]
    lines += ["| case | " + f"{first.name} ({first.unit}) | "
              + " | ".join(m.replace("_rpm", " r/min") for m in shown) + " |",
              "|---|---|" + "---|" * len(shown)]
    for r in rows[:MAX_TABLE_ROWS]:
        lines.append(f"| {r['case']} | {r[pcol]:.4g} | "
                     + " | ".join(_fmt(r.get(m)) for m in shown) + " |")
    lines.append("")
    return lines


def _is_default_rotor(campaign) -> bool:
    from rig_nodes.paths import DEFAULT_ROTOR_CONFIG
    try:
        same_file = Path(campaign.base.rotor).resolve() == DEFAULT_ROTOR_CONFIG.resolve()
    except OSError:
        return False
    # the base may replace the default unbalance: Table 1 holds for any unbalance
    return same_file and campaign.base.model == "lumped"


def _moves(campaign, rows, param, pcol, metrics, base) -> list[str]:
    """How each critical speed moves over the sweep, read at the ends and at the base value
    (interpolated on the parameter's own scale)."""
    rows = sorted(rows, key=lambda r: r[pcol])
    x = _col(rows, pcol)
    xs = np.log(x) if param.scale == "log" else x
    xb = math.log(base) if param.scale == "log" else base
    lines = [(f"How the critical speeds move with {param.name} (base config: {base:.4g} "
              f"{param.unit}):"), ""]
    for k, metric in enumerate(metrics):
        y = _col(rows, metric)
        good = np.isfinite(y)
        if good.sum() < 2:
            continue
        at_base = float(np.interp(xb, xs[good], y[good])) if xs[good][0] <= xb <= xs[good][-1] \
            else math.nan
        lo, hi = y[good][0], y[good][-1]
        text = (f"- {_label(metric)}: {lo:.0f} r/min at {x[good][0]:.3g} {param.unit} -> "
                f"{hi:.0f} r/min at {x[good][-1]:.3g} {param.unit} "
                f"({100 * (hi - lo) / lo:+.1f} %)")
        if math.isfinite(at_base):
            text += (f"; {at_base:.0f} r/min at the base value (interpolated; the ends are "
                     f"{100 * (lo / at_base - 1):+.1f} % and {100 * (hi / at_base - 1):+.1f} % "
                     "from it)")
            if (_is_default_rotor(campaign) and campaign.kind == "model"
                    and metric.startswith("crit_1xLP_") and k < len(TABLE1_RPM)):
                text += f", Table 1: {TABLE1_RPM[k]:.0f} r/min"
        lines.append(text)
    lines.append("")
    return lines


def _sampling_section(campaign, rows, out: Path, files) -> list[str]:
    import matplotlib.pyplot as plt
    # the metrics most cases have (a crossing that leaves the sweep in some draws is noise)
    metrics = [m for m in headline_metrics(campaign.kind, rows)
               if np.isfinite(_col(rows, m)).sum() >= max(2, len(rows) / 2)][:4]
    peaks = []
    for order in ("1xLP", "1xHP"):
        key = f"max peak {order} (um 0-pk)"
        vals = [max_peak(r, order) for r in rows]
        if any(math.isfinite(v) for v in vals):
            for r, val in zip(rows, vals):
                r[key] = val
            peaks.append(key)
    shown = metrics + peaks
    lines = ["## Distributions", "",
             "| metric | mean | std | 5 % | 95 % | cases |", "|---|---|---|---|---|---|"]
    for m in shown:
        y = _col(rows, m)
        y = y[np.isfinite(y)]
        if len(y):
            lines.append(f"| {m} | {y.mean():.4g} | {y.std(ddof=1) if len(y) > 1 else 0:.3g} | "
                         f"{np.quantile(y, 0.05):.4g} | {np.quantile(y, 0.95):.4g} | {len(y)} |")
    lines.append("")
    if not shown:
        return lines
    params = campaign.parameters
    fig, axes = plt.subplots(len(shown), 1 + len(params), squeeze=False,
                             figsize=(3.2 * (1 + len(params)), 2.6 * len(shown)))
    for i, m in enumerate(shown):
        y = _col(rows, m)
        good = np.isfinite(y)
        axes[i, 0].hist(y[good], bins=max(5, min(30, int(math.sqrt(good.sum())) + 1)))
        axes[i, 0].set_xlabel(m, fontsize=7)
        axes[i, 0].set_ylabel("cases")
        for j, p in enumerate(params):
            x = _col(rows, f"param.{p.name}")
            axes[i, j + 1].plot(x[good], y[good], ".", ms=4)
            if p.scale == "log":
                axes[i, j + 1].set_xscale("log")
            axes[i, j + 1].set_xlabel(f"{p.name} ({p.unit})", fontsize=7)
            axes[i, j + 1].set_ylabel(m, fontsize=7)
    fig.tight_layout()
    png = out / "distributions.png"
    fig.savefig(png, dpi=100)
    plt.close(fig)
    files["distributions_plot"] = png
    for r in rows:
        for k in peaks:
            r.pop(k, None)
    lines += [f"![distributions]({png.name})", ""]
    return lines


def _list_section(campaign, rows) -> list[str]:
    labels = sorted({k for r in rows for k in r if k.startswith("label.")})
    metrics = headline_metrics(campaign.kind, rows)[:4]
    orders = sorted({k.split("_")[1] for r in rows for k in r
                     if k.startswith("peak_") and k.endswith("_um_0pk")})
    # run cases: the steady level (second half of the record: a dwell's), model cases: the
    # peak of the steady-state response over the sweep
    what = "level" if campaign.kind == "run" else "peak"
    head = ["case", "name"] + (["fault"] if campaign.kind == "run" else []) + \
        [k.removeprefix("label.") for k in labels] + metrics + \
        [f"{what} {o} um 0-pk" for o in orders]
    lines = ["## Labels and features", "",
             ("One row per case: the labels (fault kind, the case's labels) and the features "
             "a diagnosis would use (critical speeds; per order the largest amplitude over "
             "the probes: for run cases its steady level over the second half of the record, "
             "for model cases the peak of the steady-state response)."), "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows[:MAX_TABLE_ROWS]:
        cells = [str(r["case"]), str(r.get("name", ""))]
        if campaign.kind == "run":
            cells.append(str(r.get("fault_kind", "")))
        cells += [str(r.get(k, "")) for k in labels]
        cells += [_fmt(r.get(m)) for m in metrics]
        cells += [_fmt(max_peak(r, o, what)) for o in orders]
        lines.append("| " + " | ".join(cells) + " |")
    lines.append("")
    if campaign.kind == "run":
        kinds = sorted({str(r.get("fault_kind", "")) for r in rows})
        lines += [f"Fault kinds with labelled rows: {', '.join(kinds)}", ""]
    return lines
