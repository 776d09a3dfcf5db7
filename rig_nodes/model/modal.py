"""Modal analysis of a `RotorSystem` at given LP and HP speeds.

First-order form of M q̈ + (C + G(Ω)) q̇ + K q = 0 with x = (q, q̇):
    ẋ = A x,  A = [[0, I], [−M⁻¹K, −M⁻¹(C + G)]]
Each oscillatory mode is one eigenvalue λ = −ζω_n + iω_d (ω_d > 0) with its
complex shape. Whirl is read from the shape: the orbit of every 4-DOF point is
split into forward and backward circular parts, (y, z) = F(1, −i) + B(1, i)
(forward = turning from +y to +z, the spin direction), weighted by mass.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rig_nodes.model.characters import energy_shares, mode_character
from rig_nodes.model.system import RotorSystem
from rig_nodes.units import RAD_S_PER_RPM  # noqa: F401  (re-exported: callers import it from here)

# Eigenvalues this close (relative) form a degenerate pair: at standstill, or for
# modes the spin does not touch (Jeffcott translation), any mix of the forward
# and backward circular modes is an eigenvector; we return the circular ones.
DEGENERATE_RTOL = 1e-7


@dataclass
class Mode:
    index: int
    eigenvalue: complex
    shape: np.ndarray            # complex, n_dof; largest translation = 1 (phase 0)
    forward_fraction: float      # 1 = pure forward circular whirl, 0 = pure backward
    character: str
    shares: dict[str, float] = field(repr=False)

    @property
    def frequency_hz(self) -> float:
        """Damped natural frequency ω_d / 2π."""
        return self.eigenvalue.imag / (2 * math.pi)

    @property
    def eigenvalue_modulus_hz(self) -> float:
        """|λ| / 2π of the damped eigenvalue. For one mode with viscous damping it is the
        undamped natural frequency (λ = -ζω_n ± iω_n√(1-ζ²), so |λ| = ω_n); for the
        coupled, non-proportionally damped, spinning rotor it is that only approximately
        (the undamped system's own eigenvalues differ where the damping couples modes)."""
        return abs(self.eigenvalue) / (2 * math.pi)

    @property
    def damping_ratio(self) -> float:
        return -self.eigenvalue.real / abs(self.eigenvalue)

    @property
    def log_decrement(self) -> float:
        z = self.damping_ratio
        return 2 * math.pi * z / math.sqrt(1 - z * z) if z < 1 else math.inf

    @property
    def whirl(self) -> str:
        return "forward" if self.forward_fraction >= 0.5 else "backward"

    def to_dict(self) -> dict:
        return {"mode": self.index + 1, "frequency_hz": self.frequency_hz,
                "eigenvalue_modulus_hz": self.eigenvalue_modulus_hz,
                "damping_ratio": self.damping_ratio, "log_decrement": self.log_decrement,
                "whirl": self.whirl, "forward_fraction": self.forward_fraction,
                "character": self.character,
                "energy_shares": {k: round(v, 4) for k, v in self.shares.items()}}


@dataclass
class ModalResult:
    system: RotorSystem = field(repr=False)
    omega_lp: float
    omega_hp: float
    modes: list[Mode]

    def to_dict(self) -> dict:
        # r/min -> rad/s -> r/min leaves 3000.0000000000005: a speed is good to 1e-6 r/min
        return {"model": self.system.name, "lp_rpm": round(self.omega_lp / RAD_S_PER_RPM, 6),
                "hp_rpm": round(self.omega_hp / RAD_S_PER_RPM, 6),
                "modes": [m.to_dict() for m in self.modes]}

    def table(self) -> str:
        lines = [f"Modes of the {self.system.name} model at LP {self.omega_lp / RAD_S_PER_RPM:.0f} "
                 f"r/min, HP {self.omega_hp / RAD_S_PER_RPM:.0f} r/min",
                 f"{'mode':>4} {'f_d [Hz]':>10} {'|λ|/2π [Hz]':>10} {'zeta':>8} {'log dec':>8} "
                 f"{'whirl':>9}  character"]
        for m in self.modes:
            lines.append(f"{m.index + 1:>4} {m.frequency_hz:>10.2f} "
                         f"{m.eigenvalue_modulus_hz:>10.2f} "
                         f"{m.damping_ratio:>8.4f} {m.log_decrement:>8.4f} {m.whirl:>9}  "
                         f"{m.character}")
        return "\n".join(lines)

    def plot(self, path, n_modes: int = 3):
        from rig_nodes.model.plotting import plot_mode_shapes
        return plot_mode_shapes(self, path, n_modes)


def state_matrix(system: RotorSystem, omega_lp: float, omega_hp: float,
                 damped: bool = True) -> np.ndarray:
    n = system.n_dof
    minv = _inverse_mass(system)
    damping = system.gyroscopic(omega_lp, omega_hp) + (system.C if damped else 0.0)
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -minv @ system.K
    a[n:, n:] = -minv @ damping
    return a


def _inverse_mass(system) -> np.ndarray:
    cached = getattr(system, "_minv", None)
    if cached is None:
        cached = np.linalg.inv(system.M)
        object.__setattr__(system, "_minv", cached)
    return cached


def eigen(system: RotorSystem, omega_lp: float, omega_hp: float, damped: bool = True):
    """Oscillatory eigenvalues (Im > 0, ascending) and displacement shapes (columns)."""
    return eigen_batch(system, [omega_lp], [omega_hp], damped)[0]


def eigen_batch(system: RotorSystem, omega_lp, omega_hp, damped: bool = True):
    """`eigen` at many operating points with stacked LAPACK calls (a list)."""
    return list(iter_eigen(system, omega_lp, omega_hp, damped))


# Memory of one stacked batch of state matrices and their eigenvectors; a long sweep
# of a large model is solved in batches instead of all at once.
EIG_BATCH_BYTES = 32 << 20


def iter_eigen(system: RotorSystem, omega_lp, omega_hp, damped: bool = True):
    """`eigen` at each operating point in turn, solved in stacked batches."""
    mats = system.solver_matrices()       # the system, or its projection on a basis
    n = mats.M.shape[0]
    lp = np.atleast_1d(np.asarray(omega_lp, dtype=float))
    hp = np.atleast_1d(np.asarray(omega_hp, dtype=float))
    minv = _inverse_mass(mats)
    stiffness = -minv @ mats.K
    step = max(1, EIG_BATCH_BYTES // (3 * 16 * (2 * n) ** 2))
    for first in range(0, len(lp), step):
        blp, bhp = lp[first:first + step], hp[first:first + step]
        a = np.zeros((len(blp), 2 * n, 2 * n))
        a[:, :n, n:] = np.eye(n)
        a[:, n:, :n] = stiffness
        damping = (blp[:, None, None] * mats.G["LP"] + bhp[:, None, None] * mats.G["HP"]
                   + (mats.C if damped else 0.0))
        a[:, n:, n:] = -minv @ damping
        lam, vec = np.linalg.eig(a)
        for k in range(len(blp)):
            keep = np.nonzero(lam[k].imag > 1e-9 * np.abs(lam[k]).max())[0]
            keep = keep[np.argsort(lam[k, keep].imag)]
            lk, vk = lam[k, keep], vec[k, :n, keep].T
            if system.basis is not None:
                vk = system.basis @ vk
            yield lk, split_degenerate_pairs(lk, vk)


def _spin_rotation(v: np.ndarray) -> np.ndarray:
    """S(y, z, θy, θz) = (z, −y, θz, −θy): forward circular shapes satisfy S v = −i v,
    backward ones S v = +i v (docs/conventions.md: forward turns +y -> +z)."""
    p = v.reshape(-1, 4, *v.shape[1:])
    out = np.empty_like(p)
    out[:, 0], out[:, 1], out[:, 2], out[:, 3] = p[:, 1], -p[:, 0], p[:, 3], -p[:, 2]
    return out.reshape(v.shape)


def split_degenerate_pairs(lam: np.ndarray, vec: np.ndarray) -> np.ndarray:
    """Within each pair of (numerically) equal eigenvalues, rotate the two shapes
    into the backward and forward circular modes, in that order."""
    vec = vec.copy()
    i = 0
    while i < len(lam) - 1:
        if abs(lam[i + 1] - lam[i]) <= DEGENERATE_RTOL * abs(lam[i]):
            v = vec[:, i:i + 2]
            coeff = np.linalg.lstsq(v, _spin_rotation(v), rcond=None)[0]
            mu, c = np.linalg.eig(coeff)
            order = np.argsort(-mu.imag)          # +i (backward) first, then −i (forward)
            vec[:, i:i + 2] = v @ c[:, order]
            i += 2
        else:
            i += 1
    return vec


def normalise(shape: np.ndarray) -> np.ndarray:
    """Scale so that the largest translation is 1 with zero phase (the largest
    tilt for a mode without translation)."""
    trans = shape.reshape(-1, 4)[:, :2].ravel()
    ref = trans[np.argmax(np.abs(trans))]
    if abs(ref) <= 1e-9 * np.abs(shape).max():
        ref = shape[np.argmax(np.abs(shape))]
    return shape / ref


def forward_fraction(shapes: np.ndarray, mass_diag: np.ndarray):
    """Mass-weighted share of forward circular whirl of a shape (n_dof,) or of
    each column of shapes (n_dof, n_modes)."""
    p = shapes.reshape(-1, 4, *shapes.shape[1:])
    w = mass_diag.reshape(-1, 4)
    if p.ndim == 3:
        w = w[:, :, None]
    # Translations (y, z) and tilt vectors (θz, −θy) whirl alike:
    # (a, b) = F(1, −i) + B(1, i)  ->  F = (a + ib)/2, B = (a − ib)/2.
    fwd = (w[:, 0] * np.abs(p[:, 0] + 1j * p[:, 1]) ** 2
           + w[:, 2] * np.abs(p[:, 3] - 1j * p[:, 2]) ** 2).sum(axis=0)
    bwd = (w[:, 0] * np.abs(p[:, 0] - 1j * p[:, 1]) ** 2
           + w[:, 2] * np.abs(p[:, 3] + 1j * p[:, 2]) ** 2).sum(axis=0)
    ratio = fwd / (fwd + bwd)
    return float(ratio) if np.ndim(ratio) == 0 else ratio


def make_mode(system: RotorSystem, index: int, lam: complex, vec: np.ndarray) -> Mode:
    shape = normalise(vec)
    return Mode(index=index, eigenvalue=complex(lam), shape=shape,
                forward_fraction=forward_fraction(shape, np.diag(system.M)),
                character=mode_character(shape, system.discs),
                shares=energy_shares(shape, system.discs))


def modal_analysis(system: RotorSystem, omega_lp: float = 0.0, omega_hp: float | None = None,
                   n_modes: int | None = None, damped: bool = True) -> ModalResult:
    """Modes at (Ω_LP, Ω_HP) in rad/s; HP defaults to the system's speed ratio × LP."""
    omega_hp = float(system.hp_speed(omega_lp)) if omega_hp is None else omega_hp
    lam, vec = eigen(system, omega_lp, omega_hp, damped)
    n = len(lam) if n_modes is None else min(n_modes, len(lam))
    modes = [make_mode(system, i, lam[i], vec[:, i]) for i in range(n)]
    return ModalResult(system, omega_lp, omega_hp, modes)


def mac(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Modal assurance criterion between the columns of a and of b (complex)."""
    a = a if a.ndim == 2 else a[:, None]
    b = b if b.ndim == 2 else b[:, None]
    num = np.abs(a.conj().T @ b) ** 2
    den = np.outer(np.sum(np.abs(a) ** 2, axis=0), np.sum(np.abs(b) ** 2, axis=0))
    return num / den
