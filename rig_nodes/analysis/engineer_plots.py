"""The report plots as a rotordynamics engineer reads them (Bently-style sets).

* Bode per order: x probes and y probes in separate columns (amplitude over
  phase), the phase lag unwrapped (continuous, no wrap lines), the speed axis
  the order's own shaft with the other shaft's speed on the top axis, the
  operating range shaded and named as `rig analyze` prints it, one label per
  resonance placed clear of the others;
* polar: one probe per panel, speed labels at round r/min, criticals marked;
* 1x-filtered orbits at each critical speed: per probe plane the ellipse of
  x = Re(A_x e^{i Psi}), y = Re(A_y e^{i Psi}) over one revolution, with the
  keyphasor dot (Psi = 0) and the whirl direction.

Amplitudes pk-pk (axes say so), speeds r/min, phase the Bently lag (deg).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from rig_nodes.analysis.bode import bode_curve
from rig_nodes.analysis.plots import _figure, _save, _thin
from rig_nodes.analysis.result import OrderTrackResult

RPM_PER_RAD_S = 60.0 / (2.0 * math.pi)


def _planes(result: OrderTrackResult) -> tuple[list[str], list[str]]:
    """(x-direction channels, y-direction channels); channels without _x/_y go with x."""
    xs = [c for c in result.channel_names if not c.endswith("_y")]
    ys = [c for c in result.channel_names if c.endswith("_y")]
    return xs, ys


def _speed_ratio(result: OrderTrackResult) -> float | None:
    """HP / LP speed if it is constant over the record (a locked ratio), else None."""
    w = result.shaft_speed_rad_s
    if "lp" not in w or "hp" not in w:
        return None
    lp, hp = w["lp"], w["hp"]
    moving = lp > 0.05 * max(float(np.max(lp)), 1e-300)
    if moving.sum() < 2:
        return None
    r = hp[moving] / lp[moving]
    return float(np.median(r)) if np.ptp(r) < 1e-3 * float(np.median(r)) else None


def _other_shaft_axis(ax, result: OrderTrackResult, shaft: str) -> None:
    """Top axis with the other shaft's speed (locked ratio only)."""
    ratio = _speed_ratio(result)
    if ratio is None:
        return
    to_other = ratio if shaft == "lp" else 1.0 / ratio
    other = "HP" if shaft == "lp" else "LP"
    top = ax.secondary_xaxis("top", functions=(lambda x: x * to_other, lambda x: x / to_other))
    top.set_xlabel(f"{other} speed [r/min]", fontsize=8)
    top.tick_params(labelsize=7)


def plot_bode_planes(result: OrderTrackResult, path, order, *, criticals=(),
                     operating_range_rpm=None, range_source: str = "none"):
    """Bode of one order (module doc)."""
    xs, ys = _planes(result)
    cols = [("x probes", xs)] + ([("y probes", ys)] if ys else [])
    fig, axes = _figure(2, len(cols), size=(6.0 * len(cols), 7.5))
    o = result.orders[result.order_index(order)]
    for c, (title, chans) in enumerate(cols):
        ax_a, ax_p = axes[c], axes[len(cols) + c]
        for ch in chans:
            cv = bode_curve(result, o, ch)
            k = _thin(len(cv.speed_rpm))
            good = cv.quality[k] == 0
            amp = 2.0 * cv.amplitude_0pk[k]
            line, = ax_a.plot(cv.speed_rpm[k], np.where(good, amp, np.nan), label=ch)
            ax_a.plot(cv.speed_rpm[k], np.where(good, np.nan, amp), color="0.75", lw=1.0)
            lag = cv.phase_lag_unwrapped_deg[k]
            first = np.nonzero(good)[0][:20]
            if len(first):           # the first unflagged lags in [-45, 315): a lag near 0
                ref = float(np.median(lag[first]))          # starts at 0, not at 360
                lag = lag - 360.0 * math.floor((ref + 45.0) / 360.0)
            ax_p.plot(cv.speed_rpm[k], np.where(good, lag, np.nan), color=line.get_color())
        if operating_range_rpm is not None:
            lo, hi = operating_range_rpm
            for ax in (ax_a, ax_p):
                ax.axvspan(lo, hi, color="tab:green", alpha=0.10, lw=0)
        mine = [cs for cs in criticals if cs.probe in chans]
        for cs in mine:
            for ax in (ax_a, ax_p):
                ax.axvline(cs.rpm, color="tab:red", ls="--", lw=0.7)
        from rig_nodes.model.plotting import place_labels
        place_labels(fig, ax_a, [(cs.rpm, 2.0 * cs.peak_amplitude_0pk,
                                  f"{cs.probe} {cs.rpm:.0f} r/min\n"
                                  f"AF {cs.amplification_factor:.1f}",
                                  dict(fontsize=7, color="tab:red")) for cs in mine])
        ax_a.set_title(f"{o.name}, {title}", fontsize=9)
        ax_a.set_ylabel(f"amplitude [{result.unit} pk-pk]")
        ax_a.legend(fontsize=7, loc="upper left")
        ax_p.set_ylabel("phase lag [deg] (Bently, unwrapped)")
        lo_p, hi_p = ax_p.get_ylim()
        ax_p.set_yticks(np.arange(90 * math.floor(lo_p / 90), hi_p + 1, 90))
        ax_p.set_xlabel(f"{o.shaft.upper()} speed [r/min] (the order's shaft)")
        for ax in (ax_a, ax_p):
            ax.grid(True, alpha=0.3)
        _other_shaft_axis(ax_a, result, o.shaft)
    rng = ("operating range: none" if operating_range_rpm is None else
           f"operating range {operating_range_rpm[0]:g}-{operating_range_rpm[1]:g} r/min "
           f"(shaded; from {range_source})")
    fig.suptitle(f"Bode plot {o.name} (tracking bandwidth {result.bandwidth_hz:.3g} Hz; grey = "
                 f"flagged; {rng}; red: critical speeds, run-up peak)", fontsize=9)
    _save(fig, path)
    return fig


def _nice_step(span: float, n: int = 8) -> float:
    raw = span / max(n, 1)
    mag = 10 ** math.floor(math.log10(raw)) if raw > 0 else 1.0
    return next(m * mag for m in (1, 2, 2.5, 5, 10) if m * mag >= raw)


def plot_polar_probes(result: OrderTrackResult, path, order, *, criticals=()):
    """Polar plot of one order, one probe per panel (module doc)."""
    chans = list(result.channel_names)
    ncols = min(4, len(chans))
    nrows = -(-len(chans) // ncols)
    fig, axes = _figure(nrows, ncols, polar=True, size=(3.6 * ncols, 3.9 * nrows))
    o = result.orders[result.order_index(order)]
    for ax, ch in zip(axes, chans):
        cv = bode_curve(result, o, ch)
        k = _thin(len(cv.speed_rpm))
        good = cv.quality[k] == 0
        amp = 2.0 * cv.amplitude_0pk[k]
        theta = np.radians(cv.phase_lag_deg[k])
        speed = cv.speed_rpm[k]
        ax.set_theta_zero_location("N")
        ax.set_theta_direction(-1)
        ax.plot(np.where(good, theta, np.nan), amp, lw=1.2)
        sp = speed[good]
        if len(sp) > 2:
            step = _nice_step(float(sp.max() - sp.min()), 6)
            for n in np.arange(math.ceil(sp.min() / step) * step, sp.max(), step):
                i = int(np.argmin(np.where(good, np.abs(speed - n), np.inf)))
                ax.plot(theta[i], amp[i], ".", color="k", ms=3)
                ax.annotate(f"{n:.0f}", (theta[i], amp[i]), fontsize=6, xytext=(3, 2),
                            textcoords="offset points")
        for cs in criticals:
            if cs.probe != ch or cs.order != o.name:
                continue
            i = int(np.argmin(np.abs(cv.speed_rpm - cs.rpm)))
            ax.plot(np.radians(cv.phase_lag_deg[i]), 2.0 * cv.amplitude_0pk[i], "*",
                    color="tab:red", ms=9)
        ax.set_title(ch, fontsize=9)
        ax.tick_params(labelsize=6)
    for ax in axes[len(chans):]:
        ax.set_visible(False)
    fig.suptitle(f"Polar plot {o.name}: radius {result.unit} pk-pk, angle = Bently phase lag "
                 f"(clockwise from top), labels {o.shaft.upper()} r/min, red star = critical "
                 "speed", fontsize=9)
    _save(fig, path)
    return fig


def plot_orbits(result: OrderTrackResult, path, criticals):
    """1x-filtered orbits at each critical speed (one row per critical, one panel per probe
    plane), from the order's x and y estimates at the critical's time."""
    xs, ys = _planes(result)
    pairs = [(x, x[:-2] + "_y") for x in xs if x.endswith("_x") and x[:-2] + "_y" in ys]
    rows = list(criticals)
    if not pairs or not rows:
        return None
    fig, axes = _figure(len(rows), len(pairs), size=(2.8 * len(pairs), 2.9 * len(rows)))
    psi = np.linspace(0.0, 2.0 * math.pi, 181)
    for r, cs in enumerate(rows):
        k = result.order_index(cs.order)
        i = int(np.argmin(np.abs(result.times - cs.time_s)))
        for c, (px, py) in enumerate(pairs):
            ax = axes[r * len(pairs) + c]
            ax_, ay_ = (result.amplitude[i, k, result.channel_index(p)] for p in (px, py))
            x, y = np.real(ax_ * np.exp(1j * psi)), np.real(ay_ * np.exp(1j * psi))
            ax.plot(x, y, lw=1.2)
            ax.plot(x[0], y[0], "o", color="k", ms=4)             # keyphasor: Psi = 0
            j = 12                                                  # direction of whirl
            ax.annotate("", (x[j + 3], y[j + 3]), (x[j], y[j]),
                        arrowprops=dict(arrowstyle="->", color="tab:blue"))
            lim = 1.15 * max(float(np.max(np.abs(np.concatenate([x, y])))), 1e-12)
            ax.set(xlim=(-lim, lim), ylim=(-lim, lim), aspect="equal")
            ax.axhline(0, color="0.8", lw=0.5)
            ax.axvline(0, color="0.8", lw=0.5)
            ax.tick_params(labelsize=6)
            ax.set_title(f"{px[:-2]}: {cs.order} at {cs.rpm:.0f} r/min", fontsize=7)
            if c == 0:
                ax.set_ylabel(f"y [{result.unit}]", fontsize=7)
            ax.set_xlabel(f"x [{result.unit}]", fontsize=7)
    fig.suptitle("1x-filtered orbits at the critical speeds (dot: keyphasor, arrow: whirl "
                 "direction; amplitudes 0-pk)", fontsize=9)
    _save(fig, path)
    return fig


def write_engineer_plots(analysis, out: Path) -> dict[str, Path]:
    """The plots of this module for a BagAnalysis, into `out`; {name: path}."""
    from rig_nodes.analysis.bag_analysis import one_per_resonance
    res = analysis.result
    files: dict[str, Path] = {}
    ones = [o for o in res.orders if o.harmonic == 1]
    for o in ones:
        crit = [c for c in analysis.critical_speeds if c.order == o.name]
        xs, ys = _planes(res)
        labelled = (one_per_resonance([c for c in crit if c.probe in xs])
                    + one_per_resonance([c for c in crit if c.probe in ys]))
        files[f"bode_{o.name}"] = out / f"bode_{o.name}.png"
        plot_bode_planes(res, files[f"bode_{o.name}"], o, criticals=labelled,
                         operating_range_rpm=analysis.operating_range_rpm.get(o.shaft),
                         range_source=analysis.operating_range_source)
        files[f"polar_{o.name}"] = out / f"polar_{o.name}.png"
        plot_polar_probes(res, files[f"polar_{o.name}"], o, criticals=crit)
    per = [c for o in ones for c in one_per_resonance(
        [c for c in analysis.critical_speeds if c.order == o.name])]
    if per:
        files["orbits"] = out / "orbits_at_criticals.png"
        if plot_orbits(res, files["orbits"], sorted(per, key=lambda c: c.time_s)) is None:
            del files["orbits"]
    return files
