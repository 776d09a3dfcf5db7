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


def plot_campbell(result, path, max_frequency_hz=None) -> Path:
    fig, ax = plt.subplots(figsize=(8, 5.5))
    rpm = result.lp_rpm
    whirl = result.whirl()
    for j in range(result.frequencies_hz.shape[1]):
        f = result.frequencies_hz[:, j]
        for kind, style in WHIRL_STYLE.items():
            ax.plot(rpm, np.where(whirl[:, j] == kind, f, np.nan), lw=1.4, **style)
    for source, n in result.excitations:
        speed = result.lp_speeds if source == "LP" else result.hp_speeds
        sense = " (backward)" if np.any(speed < 0) else ""
        ax.plot(rpm, n * np.abs(speed) / (2 * np.pi), color="k" if source == "LP" else "tab:red",
                lw=1, ls=":" if n > 1 else "-.", label=f"{n}x{source}{sense}")
    for c in result.critical_speeds:
        ax.plot(c.lp_rpm, c.frequency_hz, "o", ms=6, mfc="none",
                color="tab:blue" if c.whirl == "forward" else "tab:orange")
        if c.unbalance_resonance and c.order == 1:
            ax.annotate(f"{c.lp_rpm:.0f} r/min", (c.lp_rpm, c.frequency_hz),
                        textcoords="offset points", xytext=(6, -12), fontsize=8)
    ax.plot([], [], **WHIRL_STYLE["forward"], label="forward whirl")
    ax.plot([], [], **WHIRL_STYLE["backward"], label="backward whirl")
    top = max_frequency_hz or float(np.nanmax(result.frequencies_hz[:, :6])) * 1.1
    ax.set(xlim=(rpm[0], rpm[-1]), ylim=(0, top), xlabel="LP speed [r/min]",
           ylabel="natural frequency (damped) [Hz]",
           title=f"Campbell diagram ({result.system.name} model, HP = law(LP))")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    return _save(fig, path)


def plot_mode_shapes(modal, path, n_modes=3) -> Path:
    """Each mode's y-plane deflection along each rotor (real part at max response)."""
    modes = [m for m in modal.modes if m.whirl == "forward"][:n_modes] or modal.modes[:n_modes]
    fig, axes = plt.subplots(len(modes), 1, figsize=(8, 2.6 * len(modes)), squeeze=False,
                             sharex=True, layout="constrained")
    stations = modal.system.stations
    for ax, m in zip(axes[:, 0], modes):
        for rotor, color in (("LP", "tab:blue"), ("HP", "tab:red")):
            pts = stations.get(rotor, [])
            if not pts:
                continue
            x = np.array([p[0] for p in pts])
            y = np.real(np.array([p[1] for p in pts]) @ m.shape)
            ax.plot(x, y, "-o", color=color, ms=3, label=f"{rotor} rotor")
        for name, d in modal.system.discs.items():
            ax.annotate(name, (d.x, np.real(m.shape[d.dofs[0]])), fontsize=8,
                        textcoords="offset points", xytext=(3, 5))
        ax.axhline(0, color="k", lw=0.5)
        ax.set_title(f"mode {m.index + 1}: {m.frequency_hz:.1f} Hz, {m.whirl} — {m.character}",
                     fontsize=9)
        ax.set_ylabel("y (normalised)")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    axes[-1, 0].set_xlabel("axial position x [m]")
    fig.suptitle(f"Mode shapes, LP {modal.omega_lp * 60 / (2 * np.pi):.0f} r/min", fontsize=10)
    return _save(fig, path)


def plot_bode(response, path, channels=None) -> Path:
    names = response.probe_names()
    channels = channels or [n for n in names if n.endswith("_x")]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    for order, ls in (("1xLP", "-"), ("1xHP", "--")):
        for ch in channels:
            b = response.bode(ch, order)
            if not np.any(b["amplitude_0pk"]):
                continue
            line, = a1.plot(response.lp_rpm, b["amplitude_pkpk"], ls=ls, label=f"{ch} {order}")
            a2.plot(response.lp_rpm, b["phase_lag_deg"], ls=ls, color=line.get_color())
    a1.set(ylabel="amplitude [µm pk-pk]", title="Unbalance response (steady state)")
    a2.set(ylabel="phase lag [deg, Bently]", xlabel="LP speed [r/min]", ylim=(0, 360))
    for a in (a1, a2):
        a.grid(alpha=0.3)
    a1.legend(fontsize=7, ncol=2)
    return _save(fig, path)
