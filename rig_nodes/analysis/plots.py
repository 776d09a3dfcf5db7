"""PNG plots of order-tracking results (matplotlib, no pyplot state, Agg canvas).

Every function writes `path` and returns the matplotlib Figure (for tests and
further editing).  Amplitude axes say 0-pk or pk-pk, speeds are r/min, phase
is the Bently phase lag (deg, 0-360).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from rig_nodes.analysis.bode import CriticalSpeed, bode_curves, operating_range
from rig_nodes.analysis.quality import Quality
from rig_nodes.analysis.result import OrderTrackResult
from rig_nodes.errors import RigError

AMPLITUDE_KINDS = ("pkpk", "0pk")
#: Points per drawn curve: a 60 s run at 100 estimates/s has 6000 per order and
#: channel, far more than a PNG resolves; drawing all of them made the report
#: plots the slowest step of `rig run`. Peaks are marked from the full data.
MAX_PLOT_POINTS = 1500


def _thin(n: int) -> slice:
    return slice(None, None, max(1, -(-n // MAX_PLOT_POINTS)))


def _figure(rows: int, cols: int = 1, polar: bool = False, size=(9.0, 6.0)):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    kw = {"projection": "polar"} if polar else {}
    axes = [fig.add_subplot(rows, cols, i + 1, **kw) for i in range(rows * cols)]
    return fig, axes


def _amp(kind: str, values: np.ndarray) -> np.ndarray:
    if kind not in AMPLITUDE_KINDS:
        raise RigError(f"amplitude = {kind!r}: must be one of {', '.join(AMPLITUDE_KINDS)}")
    return 2.0 * values if kind == "pkpk" else values


def _label(kind: str) -> str:
    return "pk-pk" if kind == "pkpk" else "0-pk"


def _save(fig, path) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)


def _wrapped_for_plot(lag_deg: np.ndarray) -> np.ndarray:
    """Phase lag in [0, 360) with NaN at the wrap jumps, so lines do not cross the plot."""
    out = lag_deg.astype(float).copy()
    if len(out) > 1:
        jumps = np.nonzero(np.abs(np.diff(out)) > 180.0)[0]
        out[jumps + 1] = np.nan
    return out


def plot_bode(result: OrderTrackResult, path, orders=None, channels=None, *,
              amplitude: str = "pkpk", criticals: list[CriticalSpeed] | None = None,
              operating_range_rpm: Any = None):
    """Amplitude and phase lag vs shaft speed for each (order, probe); flagged
    estimates are drawn grey; critical speeds and the operating range marked."""
    curves = bode_curves(result, orders, channels)
    fig, (ax_a, ax_p) = _figure(2, size=(9.0, 7.0))
    for cv in curves:
        k = _thin(len(cv.speed_rpm))
        amp = _amp(amplitude, cv.amplitude_0pk)[k]
        good = cv.quality[k] == 0
        speed = cv.speed_rpm[k]
        line, = ax_a.plot(speed, np.where(good, amp, np.nan),
                          label=f"{cv.order.name} {cv.channel}")
        ax_a.plot(speed, np.where(good, np.nan, amp), color="0.7", lw=1.0)
        ax_p.plot(speed, _wrapped_for_plot(np.where(good, cv.phase_lag_deg[k], np.nan)),
                  color=line.get_color())
    if operating_range_rpm is not None:
        lo, hi = operating_range(operating_range_rpm)
        for ax in (ax_a, ax_p):
            ax.axvspan(lo, hi, color="tab:green", alpha=0.12, lw=0)
        ax_a.text(lo, 1.0, " operating range", transform=ax_a.get_xaxis_transform(),
                  va="top", fontsize=8, color="tab:green")
    for cs in criticals or []:
        for ax in (ax_a, ax_p):
            ax.axvline(cs.rpm, color="tab:red", ls="--", lw=0.8)
        text = f"{cs.order} {cs.probe}\n{cs.rpm:.0f} r/min, AF {cs.amplification_factor:.1f}"
        ax_a.annotate(text,
                      (cs.rpm, _amp(amplitude, np.array(cs.peak_amplitude_0pk))),
                      fontsize=7, color="tab:red", xytext=(4, -4), textcoords="offset points",
                      va="top")
    ax_a.set_ylabel(f"amplitude [{result.unit} {_label(amplitude)}]")
    ax_a.set_title(f"Bode plot (bandwidth {result.bandwidth_hz:.3g} Hz; grey = flagged)")
    ax_a.legend(fontsize=8, ncols=2)
    ax_p.set_ylabel("phase lag [deg] (Bently, 0-360)")
    ax_p.set_ylim(0.0, 360.0)
    ax_p.set_yticks(np.arange(0, 361, 90))
    ax_p.set_xlabel("shaft speed [r/min]")
    for ax in (ax_a, ax_p):
        ax.grid(True, alpha=0.3)
    _save(fig, path)
    return fig


def plot_polar(result: OrderTrackResult, path, orders=None, channels=None, *,
               amplitude: str = "pkpk", n_speed_labels: int = 6):
    """Polar (Nyquist) plot: radius = amplitude, angle = Bently phase lag, drawn
    against rotation (clockwise, 0 deg at the top); a few speeds are labelled."""
    curves = bode_curves(result, orders, channels)
    fig, (ax,) = _figure(1, polar=True, size=(7.0, 7.0))
    ax.set_theta_zero_location("N")
    ax.set_theta_direction(-1)
    for cv in curves:
        k = _thin(len(cv.speed_rpm))
        good = cv.quality[k] == 0
        amp = _amp(amplitude, cv.amplitude_0pk)[k]
        theta = np.radians(cv.phase_lag_deg[k])
        speeds = cv.speed_rpm[k]
        line, = ax.plot(np.where(good, theta, np.nan), amp, label=f"{cv.order.name} {cv.channel}")
        idx = np.nonzero(good)[0]
        for i in idx[np.linspace(0, len(idx) - 1, min(n_speed_labels, len(idx))).astype(int)] \
                if len(idx) else []:
            ax.annotate(f"{speeds[i]:.0f}", (theta[i], amp[i]), fontsize=7,
                        color=line.get_color())
    ax.set_title(f"polar plot: radius [{result.unit} {_label(amplitude)}], angle = phase lag "
                 "[deg], labels r/min", fontsize=9)
    ax.legend(fontsize=8, loc="lower left", bbox_to_anchor=(-0.1, -0.1))
    _save(fig, path)
    return fig


def plot_order_map(result: OrderTrackResult, path, channel: Any = 0, *,
                   amplitude: str = "pkpk"):
    """Top: order frequency lines vs time coloured by amplitude on `channel`, with
    ORDERS_TOO_CLOSE windows shaded.  Bottom: amplitude of each order vs time."""
    c = result.channel_index(channel)
    fig, (ax_f, ax_a) = _figure(2, size=(9.0, 7.0))
    freq = result.order_frequency_hz
    amp = _amp(amplitude, result.amplitude_0pk[:, :, c])
    vmax = float(np.nanmax(amp)) if amp.size else 1.0
    sc = None
    t = _thin(len(result.times))
    same = _coincident_labels(result)
    for k, o in enumerate(result.orders):
        sc = ax_f.scatter(result.times[t], freq[t, k], c=amp[t, k], s=3, cmap="viridis",
                          vmin=0.0, vmax=vmax if vmax > 0 else 1.0)
        if len(result.times) and not same[k]:     # one label per line: the order and its
            also = [x.name for j, x in enumerate(result.orders)   # coinciding ones
                    if same[j] == f" (= {o.name})"]
            ax_f.annotate(" = ".join([o.name] + also), (result.times[-1], freq[-1, k]),
                          fontsize=8, xytext=(3, 0), textcoords="offset points", va="center")
        ax_a.plot(result.times, amp[:, k], label=o.name + same[k],
                  ls="--" if same[k] else "-")
    close = (result.quality[:, :, c] & Quality.ORDERS_TOO_CLOSE).any(axis=1)
    _shade(ax_f, result.times, close, "tab:red", "orders too close")
    _shade(ax_a, result.times, close, "tab:red", None)
    if sc is not None:
        fig.colorbar(sc, ax=ax_f, label=f"amplitude [{result.unit} {_label(amplitude)}]")
    ax_f.set_ylabel("order frequency [Hz]")
    ax_f.set_title(f"order map, channel {result.channel_names[c]}")
    ax_a.set_ylabel(f"amplitude [{result.unit} {_label(amplitude)}]")
    ax_a.set_xlabel("time [s]")
    ax_a.legend(fontsize=8)
    for ax in (ax_f, ax_a):
        ax.grid(True, alpha=0.3)
    _save(fig, path)
    return fig


def _coincident_labels(result: OrderTrackResult) -> list[str]:
    """' (= 0.5xLP)' for an order taken from another one for most of the run (coincidence.py):
    one line, drawn twice, named so."""
    cw = result.coincident_with
    out = [""] * len(result.orders)
    if cw is None or not len(cw):
        return out
    for k in range(len(result.orders)):
        rep = cw[:, k]
        if (rep >= 0).mean() > 0.5:
            out[k] = f" (= {result.orders[int(np.bincount(rep[rep >= 0]).argmax())].name})"
    return out


def _shade(ax, times: np.ndarray, mask: np.ndarray, color: str, label: str | None) -> None:
    if not mask.any():
        return
    edges = np.diff(np.concatenate([[0], mask.astype(int), [0]]))
    starts, ends = np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0] - 1
    for n, (s, e) in enumerate(zip(starts, ends)):
        ax.axvspan(times[s], times[e], color=color, alpha=0.12, lw=0,
                   label=label if n == 0 else None)
    if label:
        ax.legend(fontsize=8, loc="upper left")


__all__ = ["plot_bode", "plot_polar", "plot_order_map"]
