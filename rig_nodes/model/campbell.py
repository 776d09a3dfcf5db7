"""Campbell diagram with mode tracking, and critical speeds per excitation.

The sweep runs over LP speed with HP given by a law HP(LP) (default: the
system's speed ratio × LP). Modes are followed from speed to speed by their
shapes: the assignment maximising the total MAC between consecutive speeds
(Hungarian algorithm), so crossing and veering branches do not swap.

A critical speed is where a tracked branch's damped natural frequency meets an
excitation line n × |LP or HP speed|: for the default model, Table 1's
3528 and 4524 r/min are the first two *forward* crossings of the 1×LP line with
HP at the configured ratio. Each crossing is refined by root finding on the
branch (the eigen-solution nearest in shape to the tracked one), not by
interpolating the grid, and kept only if the refined mode lies on its line.

Whirl and excitation direction (docs/conventions.md): a mode's whirl is forward
when its orbits turn from +y to +z, the LP spin direction (the LP frame). An
unbalance force turns with its shaft: on the LP rotor forward, on an HP spool
forward when HP co-rotates and *backward* when it counter-rotates (HP speed < 0).
Each critical speed says both (`whirl`, `excitation_whirl`); an unbalance of that
spool drives the mode resonantly when they agree (`unbalance_resonance`; with
isotropic supports the other crossings respond only through damping asymmetry).

Only modes that can resonate (damping ratio < 1/√2) are tracked; when fewer than
asked exist somewhere in the sweep, fewer branches are tracked and `note` says
why. A sweep that meets no line says "no critical speed in range".
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from rig_nodes.errors import RigError
from rig_nodes.model.characters import mode_character
from rig_nodes.model.modal import RAD_S_PER_RPM, eigen, forward_fraction, iter_eigen, mac, make_mode
from rig_nodes.model.system import RotorSystem

Excitation = tuple[str, int]      # ("LP" | "HP", harmonic n)
DEFAULT_EXCITATIONS: tuple[Excitation, ...] = (("LP", 1), ("HP", 1))
# Extra eigen-solutions considered when matching, so a branch can be followed
# when it moves past the last tracked one.
SPARE_MODES = 4
RESONANT_ZETA = 1 / math.sqrt(2)
# A refined crossing whose mode is off its excitation line by more than this
# (relative) was a tracking artefact (veering, a swapped branch) and is dropped.
CROSSING_RTOL = 1e-3


@dataclass
class CriticalSpeed:
    lp_rpm: float
    hp_rpm: float
    excitation: str          # "LP" or "HP"
    order: int               # harmonic n of the excitation line
    whirl: str               # "forward" / "backward"
    mode: str                # character
    branch: int              # tracked branch index (0-based, by frequency at the first speed)
    frequency_hz: float
    damping_ratio: float
    excitation_whirl: str = "forward"   # direction the excitation turns in the LP frame

    @property
    def unbalance_resonance(self) -> bool:
        """The mode whirls the way the excitation turns: an unbalance drives it."""
        return self.whirl == self.excitation_whirl

    @property
    def rpm(self) -> float:
        """The critical speed, in LP r/min (the sweep variable)."""
        return self.lp_rpm

    def to_dict(self) -> dict:
        return {"rpm": self.lp_rpm, "hp_rpm": self.hp_rpm, "excitation": self.excitation,
                "order": self.order, "whirl": self.whirl, "mode": self.mode,
                "branch": self.branch + 1, "frequency_hz": self.frequency_hz,
                "damping_ratio": self.damping_ratio, "excitation_whirl": self.excitation_whirl,
                "unbalance_resonance": self.unbalance_resonance}


@dataclass
class CampbellResult:
    system: RotorSystem = field(repr=False)
    lp_speeds: np.ndarray            # rad/s
    hp_speeds: np.ndarray            # rad/s
    frequencies_hz: np.ndarray       # (n_speeds, n_branches), damped natural frequencies
    damping_ratios: np.ndarray       # (n_speeds, n_branches)
    forward_fraction: np.ndarray     # (n_speeds, n_branches)
    characters: list[str]            # per branch, at the first speed
    excitations: tuple[Excitation, ...]
    critical_speeds: list[CriticalSpeed]
    note: str = ""                   # why fewer branches than asked are tracked, if so

    @property
    def lp_rpm(self) -> np.ndarray:
        return self.lp_speeds / RAD_S_PER_RPM

    @property
    def hp_rpm(self) -> np.ndarray:
        return self.hp_speeds / RAD_S_PER_RPM

    def whirl(self) -> np.ndarray:
        return np.where(self.forward_fraction >= 0.5, "forward", "backward")

    def critical(self, excitation: str = "LP", whirl: str = "forward", order: int = 1):
        return [c for c in self.critical_speeds
                if c.excitation == excitation and c.whirl == whirl and c.order == order]

    def to_dict(self) -> dict:
        return {"model": self.system.name,
                "lp_rpm": self.lp_rpm.tolist(), "hp_rpm": self.hp_rpm.tolist(),
                "branches": [{"branch": j + 1, "character_at_start": self.characters[j],
                              "frequency_hz": self.frequencies_hz[:, j].tolist(),
                              "whirl": self.whirl()[:, j].tolist()}
                             for j in range(self.frequencies_hz.shape[1])],
                "excitations": [f"{n}x{s}" for s, n in self.excitations],
                "whirl_frame": "LP: forward = orbit turning +y to +z, the LP spin direction",
                "critical_speeds": [c.to_dict() for c in self.critical_speeds],
                "note": self.note or (self.no_critical_note() if not self.critical_speeds
                                      else "")}

    def table(self) -> str:
        counter = bool(np.any(self.hp_speeds < 0))
        lines = [f"Critical speeds of the {self.system.name} model "
                 f"(LP {self.lp_rpm[0]:.0f}-{self.lp_rpm[-1]:.0f} r/min, HP/LP law as configured"
                 f"{', HP counter-rotating' if counter else ''}; whirl in the LP frame, * = "
                 f"the excitation turns the same way: unbalance resonance)",
                 f"{'LP r/min':>9} {'HP r/min':>9} {'excit.':>7} {'whirl':>11} {'f [Hz]':>8} "
                 f"{'zeta':>7}  mode"]
        for c in self.critical_speeds:
            mark = " *" if c.unbalance_resonance else "  "
            lines.append(f"{c.lp_rpm:>9.1f} {c.hp_rpm:>9.1f} {f'{c.order}x{c.excitation}':>7} "
                         f"{c.whirl:>9}{mark} {c.frequency_hz:>8.2f} {c.damping_ratio:>7.4f}  "
                         f"{c.mode}")
        if not self.critical_speeds:
            lines.append(self.no_critical_note())
        if self.note:
            lines.append(f"note: {self.note}")
        return "\n".join(lines)

    def no_critical_note(self) -> str:
        """Why the list is empty: where the branches are, against the excitation lines."""
        lowest = float(np.min(self.frequencies_hz[0]))
        fastest = max(n * np.abs(self.lp_speeds if s == "LP" else self.hp_speeds)[-1]
                      / (2 * math.pi) for s, n in self.excitations)
        return (f"no critical speed in range: no branch meets "
                f"{', '.join(f'{n}x{s}' for s, n in self.excitations)} up to LP "
                f"{self.lp_rpm[-1]:.0f} r/min (the fastest line reaches {fastest:.1f} Hz; the "
                f"lowest mode is at {lowest:.1f} Hz at LP {self.lp_rpm[0]:.0f} r/min)")

    def plot(self, path, max_frequency_hz: float | None = None):
        from rig_nodes.model.plotting import plot_campbell
        return plot_campbell(self, path, max_frequency_hz)


def hp_law_from(system: RotorSystem, ratio: float | None = None,
                law: Callable[[np.ndarray], np.ndarray] | None = None):
    if law is not None:
        return law
    return lambda omega_lp: system.hp_speed(np.asarray(omega_lp, dtype=float), ratio)


def campbell(system: RotorSystem, lp_speeds: np.ndarray, *, ratio: float | None = None,
             hp_law: Callable | None = None, n_modes: int = 8,
             excitations: tuple[Excitation, ...] = DEFAULT_EXCITATIONS,
             damped: bool = True) -> CampbellResult:
    """Sweep LP speeds (rad/s, ascending); HP from `hp_law` or `ratio`."""
    lp = np.asarray(lp_speeds, dtype=float)
    if lp.ndim != 1 or len(lp) < 2 or np.any(np.diff(lp) <= 0) or lp[0] < 0:
        raise ValueError("lp_speeds must be an ascending 1-D array of >= 2 non-negative speeds")
    # scipy.optimize on first use only: the simulation node imports the model package
    # but never draws a Campbell diagram, and this import is 0.4 s of its start-up.
    from scipy.optimize import linear_sum_assignment
    law = hp_law_from(system, ratio, hp_law)
    hp = np.asarray(law(lp), dtype=float)
    n_speeds = len(lp)

    # The oscillatory modes at each speed (with spares for the matching). Heavy damping
    # or a backward branch reaching zero frequency leaves fewer than asked somewhere:
    # then fewer branches are tracked, and the result says so.
    solutions = [_resonant(lam, vec, n_modes + SPARE_MODES)
                 for lam, vec in iter_eigen(system, lp, hp, damped)]
    counts = [len(lam) for lam, _ in solutions]
    note = ""
    if min(counts) < n_modes:
        k = int(np.argmin(counts))
        if counts[k] == 0:
            raise RigError(f"Campbell diagram of the {system.name} model: no mode can resonate "
                           f"at LP {lp[k] / RAD_S_PER_RPM:.0f} r/min (every damping ratio is "
                           f">= 0.707)")
        note = (f"{counts[k]} of the {n_modes} branches asked are tracked: at LP "
                f"{lp[k] / RAD_S_PER_RPM:.0f} r/min only {counts[k]} modes can resonate "
                f"(damping ratio < 0.707; the others are overdamped or at zero frequency)")
        n_modes = counts[k]

    freqs = np.empty((n_speeds, n_modes))
    zetas = np.empty((n_speeds, n_modes))
    fwd = np.empty((n_speeds, n_modes))
    shapes = []                      # tracked shapes per speed (n_dof, n_modes)
    prev = None
    mass_diag = np.diag(system.M)
    for k, (lam, vec) in enumerate(solutions):
        take = min(len(lam), n_modes + SPARE_MODES)
        lam, vec = lam[:take], vec[:, :take]
        if prev is None:
            cols = np.arange(n_modes)
        else:
            rows, cols = linear_sum_assignment(-mac(prev, vec))
            cols = cols[np.argsort(rows)]
        lam, vec = lam[cols], vec[:, cols]
        freqs[k] = lam.imag / (2 * math.pi)
        zetas[k] = -lam.real / np.abs(lam)
        fwd[k] = forward_fraction(vec, mass_diag)
        shapes.append(vec)
        prev = vec

    characters = [mode_character(shapes[0][:, j], system.discs) for j in range(n_modes)]
    crits = []
    for source, order in excitations:
        speeds = np.abs(lp if source == "LP" else hp)    # a line's frequency is n |Ω|
        for j in range(n_modes):
            g = freqs[:, j] - order * speeds / (2 * math.pi)
            for k in map(int, np.nonzero(np.sign(g[:-1]) * np.sign(g[1:]) < 0)[0]):
                c = _refine(system, law, source, order, j, lp, 2 * math.pi * g, k,
                            shapes[k][:, j], damped)
                line_hz = order * abs(c.lp_rpm if source == "LP" else c.hp_rpm) / 60
                if abs(c.frequency_hz - line_hz) <= CROSSING_RTOL * line_hz:
                    crits.append(c)
    crits.sort(key=lambda c: (c.excitation, c.lp_rpm))
    return CampbellResult(system, lp, hp, freqs, zetas, fwd, characters, tuple(excitations),
                          crits, note)


def _resonant(lam, vec, take):
    """The first `take` modes that can resonate: ζ < 1/√2 (a mode damped more has no
    amplitude peak at all). Overdamped pairs turned slightly complex by the gyroscopic
    coupling would otherwise sit below the real branches and be tracked instead."""
    keep = np.nonzero(-lam.real < RESONANT_ZETA * np.abs(lam))[0][:take]
    return lam[keep], vec[:, keep]


def _branch_eigen(system, law, omega_lp, ref_shape, damped):
    lam, vec = eigen(system, omega_lp, float(law(omega_lp)), damped)
    j = int(np.argmax(mac(ref_shape, vec)[0]))
    return lam[j], vec[:, j]


def _refine(system, law, source, order, branch, lp, g_grid, k, ref_shape,
            damped) -> CriticalSpeed:
    """Crossing of one branch with one excitation line between grid speeds k, k+1.

    A cubic through the neighbouring grid values gives the start and the slope;
    Newton steps on the exact eigen-solution (the one nearest in shape to the
    tracked branch) converge in one or two solves. Brent's method is the fallback.
    """
    def g(omega_lp):
        lam, vec = _branch_eigen(system, law, omega_lp, ref_shape, damped)
        excite = omega_lp if source == "LP" else float(law(omega_lp))
        return lam.imag - order * abs(excite), lam, vec

    lo, hi = lp[k], lp[k + 1]
    idx = np.arange(max(k - 1, 0), min(k + 3, len(lp)))
    poly = np.polynomial.Polynomial.fit(lp[idx], g_grid[idx], len(idx) - 1)
    roots = [r.real for r in poly.roots() if abs(r.imag) < 1e-9 * hi and lo <= r.real <= hi]
    omega = roots[0] if roots else lo + (hi - lo) * g_grid[k] / (g_grid[k] - g_grid[k + 1])
    slope = poly.deriv()
    tol = 1e-9 * hi
    for _ in range(4):
        value, lam, vec = g(omega)
        step = value / slope(omega)
        omega -= step
        if abs(step) < tol:
            break
    else:
        from scipy.optimize import brentq
        try:
            omega = float(brentq(lambda w: g(w)[0], lo, hi, xtol=tol))
        except ValueError:
            pass   # a veering pair confused the shape matching: keep the Newton estimate
    _, lam, vec = g(omega)
    mode = make_mode(system, branch, lam, vec)
    hp = float(law(omega))
    spin = omega if source == "LP" else hp
    return CriticalSpeed(lp_rpm=float(omega) / RAD_S_PER_RPM,
                         hp_rpm=hp / RAD_S_PER_RPM, excitation=source,
                         order=order, whirl=mode.whirl, mode=mode.character, branch=branch,
                         frequency_hz=mode.frequency_hz, damping_ratio=mode.damping_ratio,
                         excitation_whirl="forward" if float(spin) >= 0 else "backward")
