"""PNG plots of model results (matplotlib, no display needed)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np

# Files only, never a window (no display needed): the non-interactive backend.
plt.switch_backend("Agg")

WHIRL_STYLE: dict[str, dict[str, Any]] = {"forward": dict(color="tab:blue", ls="-"),
               "backward": dict(color="tab:orange", ls="--")}


def _save(fig, path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


def speed_law_text(lp_speeds, hp_speeds) -> str:
    """'HP = 1.5 x LP' for a constant ratio, else 'HP = law(LP)' (a table)."""
    lp, hp = np.asarray(lp_speeds, float), np.asarray(hp_speeds, float)
    moving = lp > 1e-9 * max(float(np.max(np.abs(lp))), 1e-300)
    if not moving.any():
        return "HP = law(LP)"
    ratio = hp[moving] / lp[moving]
    if np.ptp(ratio) <= 1e-6 * abs(float(np.mean(ratio))):
        return f"HP = {float(np.mean(ratio)):.4g} × LP"
    return "HP = law(LP) (table)"


LABEL_OFFSETS = [(7, -13), (7, 5), (-7, 5), (-7, -13), (7, 18), (7, -26), (-7, 18),
                 (-7, -26), (7, 31), (7, -39), (-7, 31), (-7, -39)]


def place_labels(fig, ax, labels) -> None:
    """Annotate each (x, y, text, style) at the first offset (points) where it overlaps no
    label placed before and stays inside the axes; a label away from its point gets a
    leader line; a label with style ``optional=True`` is left out where no place is free
    (its marker stays)."""
    renderer = fig.canvas.get_renderer()
    box = ax.get_window_extent(renderer)
    placed: list[Any] = []
    for x, y, text, style in labels:
        style = dict(style)
        optional = style.pop("optional", False)    # dropped where there is no free place
        ann: Any = None
        free = False
        for dx, dy in LABEL_OFFSETS:
            if ann is not None:
                ann.remove()
            far = abs(dy) > 15
            ann = ax.annotate(text, (x, y), textcoords="offset points", xytext=(dx, dy),
                              ha="left" if dx > 0 else "right", va="center",
                              arrowprops=dict(arrowstyle="-", lw=0.5, color="gray")
                              if far else None, **style)
            ext = ann.get_window_extent(renderer)
            inside = (ext.x0 >= box.x0 and ext.x1 <= box.x1 and ext.y0 >= box.y0
                      and ext.y1 <= box.y1)
            if inside and not any(ext.overlaps(o) for o in placed):
                free = True
                break
        if optional and not free:
            ann.remove()
            continue
        placed.append(ann.get_window_extent(renderer))


def plot_campbell(result, path, max_frequency_hz=None) -> Path:
    """Branches coloured by whirl, the excitation lines (``rig campbell --harmonics 1 2``
    adds the 2x lines), every crossing marked and labelled with the speed of its line's
    shaft (and LP for an HP line); branches that would leave the axes are not drawn."""
    fig, ax = plt.subplots(figsize=(9.5, 5.8))
    rpm = result.lp_rpm
    whirl = result.whirl()
    lines_top = max(n * float(np.max(np.abs(result.lp_speeds if s == "LP" else result.hp_speeds)))
                    / (2 * np.pi) for s, n in result.excitations)
    top = max_frequency_hz or 1.1 * lines_top
    for j in range(result.frequencies_hz.shape[1]):
        f = result.frequencies_hz[:, j]
        if np.nanmax(f) > top:          # would run out of the axes: leave it out
            continue
        for kind, style in WHIRL_STYLE.items():
            ax.plot(rpm, np.where(whirl[:, j] == kind, f, np.nan), lw=1.4, **style)
    for source, n in result.excitations:
        speed = result.lp_speeds if source == "LP" else result.hp_speeds
        sense = " (backward)" if np.any(speed < 0) else ""
        ax.plot(rpm, n * np.abs(speed) / (2 * np.pi), color="k" if source == "LP" else "tab:red",
                lw=1, ls=":" if n > 1 else "-.", label=f"{n}×{source}{sense}")
    ax.set(xlim=(rpm[0], rpm[-1]), ylim=(0, top))
    labels = []
    # the crossings an unbalance drives first (bold): they get the free places next to
    # their markers; the others (the whirl an unbalance does not drive) small
    for c in sorted(result.critical_speeds,
                    key=lambda c: (not c.unbalance_resonance, c.lp_rpm)):
        if c.frequency_hz > top:
            continue
        driven = c.unbalance_resonance
        ax.plot(c.lp_rpm, c.frequency_hz, "o", ms=6, mfc="none",
                color="tab:blue" if c.whirl == "forward" else "tab:orange")
        text = (f"{c.lp_rpm:.0f}" if c.excitation == "LP"
                else f"HP {c.hp_rpm:.0f} (LP {c.lp_rpm:.0f})")
        labels.append((c.lp_rpm, c.frequency_hz, text,
                       dict(fontsize=7.5 if driven else 6.5,
                            color="k" if driven else "tab:orange",
                            fontweight="bold" if driven else "normal",
                            optional=not driven)))
    place_labels(fig, ax, labels)
    ax.plot([], [], **WHIRL_STYLE["forward"], label="forward whirl")
    ax.plot([], [], **WHIRL_STYLE["backward"], label="backward whirl")
    ax.plot([], [], "o", mfc="none", color="gray",
            label="crossing, r/min\n(bold: the whirl an\nunbalance drives)")
    law = speed_law_text(result.lp_speeds, result.hp_speeds)
    ax.set(xlim=(rpm[0], rpm[-1]), ylim=(0, top), xlabel="LP speed [r/min]",
           ylabel="natural frequency (damped) [Hz]",
           title=f"Campbell diagram ({result.system.name} model, {law})")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, borderaxespad=0)
    return _save(fig, path)


def whirl_label(modal, mode) -> str:
    """'forward' / 'backward', or 'x/y pair' where the other whirl has the same frequency
    (standstill: no gyroscopic split, so the pair has no whirl direction)."""
    for other in modal.modes:
        if other is not mode and other.whirl != mode.whirl and \
                abs(other.frequency_hz - mode.frequency_hz) <= 1e-3 * mode.frequency_hz:
            return "x/y pair (no whirl direction at this speed)"
    return f"{mode.whirl} whirl"


def _draw_shape(ax, system, shape) -> None:
    """Deflection along each rotor at the instant of largest response (solid) and the whirl
    orbit radius |.| (dotted, the envelope of the whirling shape); discs named."""
    rows = np.array([p[1] for r in ("LP", "HP") for p in system.stations.get(r, [])])
    if len(rows):
        # the instant the largest station deflection in the y plane peaks: it real, +1
        ys = rows @ shape
        peak = ys[np.argmax(np.abs(ys))]
        shape = shape / peak if abs(peak) > 0 else shape
    for rotor, color in (("LP", "tab:blue"), ("HP", "tab:red")):
        pts = system.stations.get(rotor, [])
        if not pts:
            continue
        x = np.array([p[0] for p in pts])
        v = np.array([p[1] for p in pts]) @ shape
        ax.plot(x, np.real(v), "-o", color=color, ms=3, label=f"{rotor} rotor")
        ax.plot(x, np.abs(v), ":", color=color, lw=1)
        ax.plot(x, -np.abs(v), ":", color=color, lw=1)
    for name, d in system.discs.items():
        ax.annotate(name, (d.x, np.real(shape[d.dofs[0]])), fontsize=8,
                    textcoords="offset points", xytext=(3, 5))
    ax.axhline(0, color="k", lw=0.5)
    ax.set_ylabel("y (normalised)")
    ax.grid(alpha=0.3)


def plot_mode_shapes(modal, path, n_modes=3) -> Path:
    """Each mode's deflection along each rotor (y plane at the instant of largest response;
    dotted: the whirl orbit radius, which the x plane shows a quarter period later)."""
    modes = [m for m in modal.modes if m.whirl == "forward"][:n_modes] or modal.modes[:n_modes]
    fig, axes = plt.subplots(len(modes), 1, figsize=(8, 2.6 * len(modes)), squeeze=False,
                             sharex=True, layout="constrained")
    for ax, m in zip(axes[:, 0], modes):
        _draw_shape(ax, modal.system, m.shape)
        ax.set_title(f"mode {m.index + 1}: {m.frequency_hz:.1f} Hz, {whirl_label(modal, m)} — "
                     f"{m.character}", fontsize=9)
    axes[0, 0].legend(fontsize=8)
    axes[-1, 0].set_xlabel("axial position x [m]")
    fig.suptitle(f"Mode shapes, LP {modal.omega_lp * 60 / (2 * np.pi):.0f} r/min, HP "
                 f"{modal.omega_hp * 60 / (2 * np.pi):.0f} r/min (solid: y plane; dotted: "
                 "whirl orbit radius)", fontsize=10)
    return _save(fig, path)


def plot_critical_mode_shapes(system, crossings, path) -> Path:
    """The mode of each forward crossing (model critical speed) at that speed: the shape the
    rotor whirls in there, next to the standstill shapes of `plot_mode_shapes`."""
    from rig_nodes.model.modal import RAD_S_PER_RPM, modal_analysis
    crossings = list(crossings)
    fig, axes = plt.subplots(max(len(crossings), 1), 1, figsize=(8, 2.6 * max(len(crossings), 1)),
                             squeeze=False, sharex=True, layout="constrained")
    for ax, c in zip(axes[:, 0], crossings):
        modal = modal_analysis(system, c.lp_rpm * RAD_S_PER_RPM, c.hp_rpm * RAD_S_PER_RPM)
        m = min(modal.modes, key=lambda m: (m.whirl != c.whirl,
                                            abs(m.frequency_hz - c.frequency_hz)))
        _draw_shape(ax, system, m.shape)
        ax.set_title(f"{c.order}×{c.excitation} critical, LP {c.lp_rpm:.0f} / HP {c.hp_rpm:.0f} "
                     f"r/min: mode {m.index + 1}, {m.frequency_hz:.1f} Hz, {m.whirl} — "
                     f"{m.character}", fontsize=9)
    if not crossings:
        axes[0, 0].text(0.5, 0.5, "no forward crossing in range", ha="center",
                        transform=axes[0, 0].transAxes)
    axes[0, 0].legend(fontsize=8)
    axes[-1, 0].set_xlabel("axial position x [m]")
    fig.suptitle("Mode shapes at the model's critical speeds (solid: y plane; dotted: whirl "
                 "orbit radius)", fontsize=10)
    return _save(fig, path)


def plot_bode(response, path, channels=None) -> Path:
    """Steady-state unbalance response as the measured Bode of `rig analyze` draws it:
    each order against its own shaft's speed (1xLP: LP, 1xHP: HP; the other shaft on the
    top axis), amplitude pk-pk over the Bently phase lag, unwrapped."""
    names = response.probe_names()
    channels = channels or [n for n in names if n.endswith("_x")]
    fig, axes = plt.subplots(2, 2, figsize=(12, 7), sharex="col", layout="constrained")
    lp, hp = np.asarray(response.lp_rpm, float), np.asarray(response.hp_rpm, float)
    for col, (order, speed, other, other_name) in enumerate(
            (("1xLP", lp, hp, "HP"), ("1xHP", hp, lp, "LP"))):
        a1, a2 = axes[0, col], axes[1, col]
        drawn = False
        for ch in channels:
            b = response.bode(ch, order)
            if not np.any(b["amplitude_0pk"]):
                continue
            drawn = True
            line, = a1.plot(speed, b["amplitude_pkpk"], label=ch)
            lag = np.degrees(np.unwrap(np.radians(b["phase_lag_deg"])))
            lag -= 360.0 * np.floor(lag[0] / 360.0)
            a2.plot(speed, lag, color=line.get_color())
        shaft = order[2:]
        a1.set(ylabel="amplitude [µm pk-pk]", title=f"{order}: response to the {shaft} unbalance")
        a2.set(ylabel="phase lag [deg, Bently, unwrapped]",
               xlabel=f"{shaft} speed [r/min] (the order's shaft)")
        moving = speed > 0
        if moving.sum() > 1:
            ratio = np.median(other[moving] / speed[moving])
            if np.ptp(other[moving] / speed[moving]) < 1e-6 * ratio:
                top = a1.secondary_xaxis("top", functions=(lambda x, r=ratio: x * r,
                                                           lambda x, r=ratio: x / r))
                top.set_xlabel(f"{other_name} speed [r/min]", fontsize=8)
        for a in (a1, a2):
            a.grid(alpha=0.3)
        if drawn:
            a1.legend(fontsize=7)
    fig.suptitle("Unbalance response (steady state, model)", fontsize=10)
    return _save(fig, path)
