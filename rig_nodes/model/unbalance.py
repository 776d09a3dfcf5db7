"""Steady-state unbalance response of a dual rotor.

LP unbalances excite at Ω_LP, HP ones at Ω_HP; the operating point (both
speeds) sets the gyroscopic matrix for both parts. For q = Re(Q e^{iωt}):
    [K − ω²M + iω(C + G(Ω_LP, Ω_HP))] Q = F̂,   F̂ = Σ U Ω² e^{iβ} b_disc
and any output is the sum of the two harmonic parts. The speed sweep solves all
speeds at once (batched LAPACK).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rig_nodes.model.config import RotorConfig, UnbalanceParams
from rig_nodes.model.system import RotorSystem
from rig_nodes.units import RAD_S_PER_RPM

ORDERS = ("1xLP", "1xHP")
SOLVE_BYTES = 32 << 20       # one stacked batch of dynamic stiffness matrices (a few copies live)


@dataclass(frozen=True)
class Unbalance:
    disc: str
    amount: float          # kg m
    phase_deg: float = 0.0  # heavy spot from the keyphasor mark, spin direction

    @classmethod
    def from_config(cls, u: UnbalanceParams) -> Unbalance:
        return cls(u.disc, u.amount, u.phase_deg)


def default_unbalances(cfg: RotorConfig) -> list[Unbalance]:
    return [Unbalance.from_config(u) for u in cfg.unbalance]


def dynamic_stiffness(system, omega_exc, omega_lp, omega_hp) -> np.ndarray:
    """(n, n_dof, n_dof) complex Z for arrays of excitation and shaft speeds
    (of a RotorSystem or of its `solver_matrices()` projection)."""
    w = np.asarray(omega_exc, dtype=float)[:, None, None]
    g = (np.asarray(omega_lp, dtype=float)[:, None, None] * system.G["LP"]
         + np.asarray(omega_hp, dtype=float)[:, None, None] * system.G["HP"])
    return system.K - w**2 * system.M + 1j * w * (system.C + g)


def force_pattern(system: RotorSystem, unbalances, rotor: str) -> np.ndarray:
    """Σ U e^{iβ} b for the unbalances on discs of one rotor (multiply by Ω²)."""
    f = np.zeros(system.n_dof, dtype=complex)
    for u in unbalances:
        if system.discs[u.disc].rotor == rotor:
            f += u.amount * np.exp(1j * np.radians(u.phase_deg)) * system.unbalance_vector(u.disc)
    return f


@dataclass
class UnbalanceResponse:
    system: RotorSystem = field(repr=False)
    unbalances: list[Unbalance]
    lp_speeds: np.ndarray                 # rad/s
    hp_speeds: np.ndarray                 # rad/s
    dof: dict[str, np.ndarray]            # order -> (n_speeds, n_dof) complex, m / rad

    @property
    def lp_rpm(self):
        return self.lp_speeds / RAD_S_PER_RPM

    @property
    def hp_rpm(self):
        return self.hp_speeds / RAD_S_PER_RPM

    def excitation_speed(self, order: str) -> np.ndarray:
        return self.lp_speeds if order == "1xLP" else self.hp_speeds

    def probes(self, order: str) -> np.ndarray:
        """(n_speeds, n_probe_channels) complex amplitude, m (0-pk, math phase)."""
        return self.dof[order] @ self.system.probe_matrix.T

    def bearing_forces(self, order: str) -> np.ndarray:
        """(n_speeds, n_bearing_channels) complex amplitude, N (0-pk)."""
        w = self.excitation_speed(order)[:, None]
        s = self.system
        return (self.dof[order] @ s.bearing_stiffness_map.T
                + 1j * w * (self.dof[order] @ s.bearing_damping_map.T))

    def probe_names(self) -> list[str]:
        return [c.name for c in self.system.probe_channels]

    def bearing_names(self) -> list[str]:
        return [c.name for c in self.system.bearing_channels]

    def bode(self, channel: str, order: str = "1xLP") -> dict[str, np.ndarray]:
        """Amplitude (µm 0-pk and pk-pk), math phase and Bently lag (deg) at a probe."""
        z = self.probes(order)[:, self.probe_names().index(channel)]
        return bode_columns(z * 1e6, self.lp_rpm, self.hp_rpm)

    def to_dict(self) -> dict:
        out = {"model": self.system.name, "lp_rpm": self.lp_rpm.tolist(),
               "hp_rpm": self.hp_rpm.tolist(),
               "unbalances": [u.__dict__ for u in self.unbalances],
               "conventions": {"amplitude": "0-pk and pk-pk", "math_phase_deg":
                               "u = A cos(Psi + phi)",
                               "phase_lag_deg": "Bently lag = (-phi) mod 360"},
               "probes_um": {}, "bearing_forces_N": {}}
        for order in ORDERS:
            p = self.probes(order)
            out["probes_um"][order] = {n: {k: v.tolist() for k, v in
                                           bode_columns(p[:, i] * 1e6).items()}
                                       for i, n in enumerate(self.probe_names())}
            f = self.bearing_forces(order)
            out["bearing_forces_N"][order] = {
                n: {"amplitude_0pk": np.abs(f[:, i]).tolist(),
                    "math_phase_deg": np.degrees(np.angle(f[:, i])).tolist()}
                for i, n in enumerate(self.bearing_names())}
        return out

    def table(self) -> str:
        """Peak of each probe's response per order (um 0-pk and pk-pk, LP r/min)."""
        lines = [f"Unbalance response peaks of the {self.system.name} model (steady state, "
                 f"LP {self.lp_rpm[0]:.0f}-{self.lp_rpm[-1]:.0f} r/min, probe amplitude "
                 f"um 0-pk / pk-pk)",
                 f"{'probe':>6} {'order':>5} {'peak 0-pk':>10} {'pk-pk':>8} {'at LP r/min':>12}"]
        for name in self.probe_names():
            for order in ORDERS:
                b = self.bode(name, order)
                k = int(np.argmax(b["amplitude_0pk"]))
                if b["amplitude_0pk"][k] > 0:
                    # A maximum at an end of the sweep is no resonance peak.
                    edge = "  (end of range: no peak inside)" if k in (0, len(b["lp_rpm"]) - 1) \
                        and len(b["lp_rpm"]) > 2 else ""
                    lines.append(f"{name:>6} {order:>5} {b['amplitude_0pk'][k]:>10.2f} "
                                 f"{b['amplitude_pkpk'][k]:>8.2f} {self.lp_rpm[k]:>12.1f}{edge}")
        if len(lines) == 2:
            lines.append("no response: every unbalance amount is zero")
        return "\n".join(lines)

    def plot(self, path, channels: list[str] | None = None):
        from rig_nodes.model.plotting import plot_bode
        return plot_bode(self, path, channels)


def bode_columns(z: np.ndarray, lp_rpm=None, hp_rpm=None) -> dict[str, np.ndarray]:
    phase = np.degrees(np.angle(z))
    out = {"amplitude_0pk": np.abs(z), "amplitude_pkpk": 2 * np.abs(z),
           "math_phase_deg": phase, "phase_lag_deg": np.mod(-phase, 360.0)}
    if lp_rpm is not None:
        out["lp_rpm"], out["hp_rpm"] = lp_rpm, hp_rpm
    return out


def unbalance_response(system: RotorSystem, unbalances, lp_speeds, *,
                       ratio: float | None = None, hp_speeds=None) -> UnbalanceResponse:
    """Steady-state response over LP speeds (rad/s); HP = ratio × LP unless given."""
    lp = np.atleast_1d(np.asarray(lp_speeds, dtype=float))
    hp = (system.hp_speed(lp, ratio) if hp_speeds is None
          else np.broadcast_to(np.asarray(hp_speeds, dtype=float), lp.shape))
    unbalances = list(unbalances)
    for u in unbalances:
        if u.disc not in system.discs:
            raise ValueError(f"unbalance disc {u.disc!r}: allowed {', '.join(system.discs)}")
    dof = {}
    for order, rotor, w in (("1xLP", "LP", lp), ("1xHP", "HP", hp)):
        f = force_pattern(system, unbalances, rotor)
        if not f.any():
            dof[order] = np.zeros((len(lp), system.n_dof), dtype=complex)
            continue
        mats, basis = system.solver_matrices(), system.basis
        if basis is not None:
            f = basis.T @ f                       # generalised forces of the basis
        n = mats.M.shape[0]
        q = np.empty((len(lp), n), dtype=complex)
        # In chunks: the stacked dynamic stiffness is 16 n² bytes per speed.
        step = max(1, SOLVE_BYTES // (16 * n * n))
        for a in range(0, len(lp), step):
            s = slice(a, a + step)
            rhs = (w[s, None] ** 2 * f[None, :])[..., None]
            q[s] = np.linalg.solve(dynamic_stiffness(mats, w[s], lp[s], hp[s]), rhs)[..., 0]
        dof[order] = q if basis is None else q @ basis.T
    return UnbalanceResponse(system, unbalances, lp, np.asarray(hp, dtype=float), dof)
