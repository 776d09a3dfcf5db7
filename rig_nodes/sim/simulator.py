"""Time-domain simulator of the dual rotor with time-varying LP and HP speeds.

    sim = Simulator(system, unbalances, SimConfig())
    sim.set_setpoint(lp_rad_s, hp_rad_s)
    block = sim.run(200)            # SimBlock: probes (µm), bearing forces (N), shafts, keyphasors

Works with any `RotorSystem` (lumped or FE): modes above the cutoff are
carried quasi-statically (see basis.py), which is the modal reduction that keeps
the FE model fast. Deterministic: the same system, config, setpoints and seed
give bit-identical samples, however the run is cut into blocks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from rig_nodes.errors import ConfigError, RigError
from rig_nodes.model.system import RotorSystem
from rig_nodes.sim.basis import ModalBasis, Operators
from rig_nodes.sim.basis_cache import basis_table, lattice_speeds
from rig_nodes.sim.config import MAX_ANGLE_PER_SAMPLE, SimConfig
from rig_nodes.sim.kernel import advance
from rig_nodes.sim.sensors import ProbeConditioning

if TYPE_CHECKING:
    from rig_nodes.sim.faulted import FaultIntegrator

CHUNK = 4096   # samples per compiled-loop call
SHAFT_CHANNELS = ("lp_angle", "lp_speed", "hp_angle", "hp_speed")
SHAFT_UNITS = ("rad", "rad/s", "rad", "rad/s")
# Precision of each published block (rig_interfaces/SampleBlock data or data32): probes
# (um) and bearing forces (N) in float32, 6e-8 relative, far below the probe noise;
# shaft angles of thousands of radians (and their speeds) in float32 relative to each
# channel's line through the block's ends (float64 origin and step): 6e-8 of the
# distance from the line, < 1e-9 rad in a run-up (float32 of the angle: ~1e-4 rad).
BLOCK_PRECISION = {"probes": "float32", "bearing_forces": "float32",
                   "shaft_block": "float32_line"}
# A probe displacement this large is a divergence, not a vibration: rotor-to-casing
# clearances are millimetres. Checked once per block (a max over the block's outputs).
MAX_PROBE_DISPLACEMENT_M = 1.0


class SimulationDiverged(RigError):
    """The outputs left the physical range: the run stops before they are published."""


@dataclass
class SimBlock:
    t0: float                          # s, time of the first sample
    dt: float                          # s
    first_sample: int                  # index of the first sample since t = 0
    probes_um: np.ndarray              # (n, n_probe) displacement, µm
    forces_n: np.ndarray               # (n, n_bearing) bearing forces, N
    shaft: np.ndarray                  # (n, 4) lp_angle, lp_speed, hp_angle, hp_speed
    keyphasor: dict[str, tuple[int, np.ndarray]] = field(default_factory=dict)
    rebases: int = 0                   # re-diagonalisations during the block

    @property
    def n(self) -> int:
        return len(self.shaft)

    @property
    def times(self) -> np.ndarray:
        return self.t0 + self.dt * np.arange(self.n)


class Simulator:
    def __init__(self, system: RotorSystem, unbalances, config: SimConfig | None = None,
                 faults=None):
        self.system = system
        self.unbalances = list(unbalances)
        self.config = config or SimConfig()
        c = self.config
        self.dt = c.dt
        self.step = 0
        self.omega = np.array(c.initial_speed, dtype=float)
        self.psi = np.zeros(2)
        self.setpoint = self.omega.copy()
        self.revolutions = np.zeros(2, dtype=np.int64)    # keyphasor events so far
        self.next_turn = np.full(2, 2 * math.pi)          # angle of each shaft's next event
        # ... and of its next event turning backward (a counter-rotating HP spool): the
        # kernel fires on rising angles, `_backward_events` on falling ones.
        self.next_back_turn = np.full(2, -2 * math.pi)
        self.tau = np.array(c.time_constant, dtype=float)
        self.amax = np.array(c.max_accel, dtype=float)
        self.tol = np.full(2, c.rebase_speed_step)
        # Speed offsets from the basis the residual series covers: the refresh speeds stay
        # within tol of the basis, plus what a call that starts after a rebase carries
        # over (beyond it the kernel sums exactly).
        self.residual_reach = 2.0 * c.rebase_speed_step
        self.coef_omega = self.omega.copy()
        self.rebases = 0
        self.operators = Operators(system, self.unbalances)
        # Lattice of basis speeds while the rig moves (see _basis): half the tolerance.
        self.lattice = 0.5 * c.rebase_speed_step
        self.bases = basis_table(self.operators, c.modal_cutoff_hz, self.lattice)
        self.basis: ModalBasis = self._basis(self.setpoint, held=True)
        self.eta = np.zeros(len(self.basis.lam), dtype=complex)
        self.probes = ProbeConditioning(
            [ch.name for ch in system.probe_channels],
            [ch.rotor or "LP" for ch in system.probe_channels],
            c.probe_gain, c.probe_noise_um_rms, c.probe_runout_um_0pk, c.seed)
        self.n_probe = len(system.probe_channels)
        self.diverged = ""                                 # why the run stopped, if it did
        # Fault forces (rig_nodes/sim/faulted.py): None until a fault is set, so a run
        # without faults never leaves the linear kernel's code path.
        self.faults: FaultIntegrator | None = None
        if faults:
            self.set_faults(faults)

    # ------------------------------------------------------------ state
    @property
    def time(self) -> float:
        return self.step * self.dt

    @property
    def probe_names(self) -> list[str]:
        return [ch.name for ch in self.system.probe_channels]

    @property
    def bearing_names(self) -> list[str]:
        return [ch.name for ch in self.system.bearing_channels]

    def set_setpoint(self, lp: float, hp: float) -> None:
        """Speed setpoints, rad/s (validated upstream; non-finite values are refused here too).
        LP >= 0; HP of either sign (negative: a counter-rotating HP spool)."""
        if not (math.isfinite(lp) and math.isfinite(hp)) or lp < 0:
            raise ValueError(f"setpoint ({lp!r}, {hp!r}) rad/s: must be finite, LP >= 0")
        self._check_speed(max(lp, abs(hp)))
        self.setpoint[:] = (lp, hp)

    def _check_speed(self, omega: float) -> None:
        if omega * self.dt > MAX_ANGLE_PER_SAMPLE:
            raise ValueError(f"setpoint {omega:.6g} rad/s: at most "
                             f"{MAX_ANGLE_PER_SAMPLE / self.dt:.6g} rad/s at "
                             f"{self.config.sample_rate_hz:g} Hz ({MAX_ANGLE_PER_SAMPLE:g} rad "
                             f"per sample)")

    def set_state(self, q: np.ndarray, qdot: np.ndarray | None = None) -> None:
        """Physical initial displacement (and velocity) of the kept modes."""
        n = self.system.n_dof
        x = np.concatenate([q, np.zeros(n) if qdot is None else qdot])
        self.eta = self.basis.modal_state(x).astype(complex)

    def physical_state(self) -> np.ndarray:
        return self.basis.physical_state(self.eta)

    def set_faults(self, specs, ids: list[str] | None = None) -> None:
        """Replace the faults (FaultSpec list, checked; ConfigError names the field). The
        response to earlier faults rings on; [] stops the fault forces."""
        if self.faults is None:
            if not specs:
                return
            from rig_nodes.sim.faulted import FaultIntegrator
            self.faults = FaultIntegrator(self, specs, ids)
        else:
            self.faults.set(specs, ids)

    def fault_labels(self, t: float | None = None) -> list[dict]:
        """Every fault set, its parameters and whether it acts at t (default: now)."""
        return [] if self.faults is None else self.faults.labels(self.time if t is None else t)

    # ------------------------------------------------------------ running
    def run(self, n: int, setpoints: np.ndarray | None = None) -> SimBlock:
        """Advance n samples. setpoints: (n, 2) rad/s per sample, else the held setpoint."""
        c, dt = self.config, self.dt
        if setpoints is None:
            sp = np.empty((n, 2))
            sp[:] = self.setpoint
        else:
            sp = np.ascontiguousarray(setpoints, dtype=float)
            message = ("setpoints must be a finite (n, 2) array in rad/s with a non-negative "
                       "LP column (HP < 0: counter-rotating)")
            if sp.shape != (n, 2):
                raise ValueError(message)
            if n:
                # NaN fails `lp_low >= 0` (LP column) or isfinite(high) (max propagates NaN)
                lp_low, high = float(sp[:, 0].min()), float(np.abs(sp).max())
                if not (lp_low >= 0 and math.isfinite(high)):
                    raise ValueError(message)
                self._check_speed(high)
        if self.diverged:
            raise SimulationDiverged(self.diverged)
        out = np.empty((n, self.basis.c_out.shape[0]))
        shaft = np.empty((n, 4))
        # At most one crossing per step per shaft: Ω Δt <= MAX_ANGLE_PER_SAMPLE < 2π (checked
        # on the setpoints here and on the initial speeds by sim_config).
        events = np.empty((2, n + 1))
        n_events = np.zeros(2, dtype=np.int64)
        first, t0, rebases, done = self.step, self.time, 0, 0
        just_rebased = False
        while done < n:
            b = self.basis
            # Chunks that stay in cache; a chunk also ends where a rebase is due.
            todo = min(n - done, CHUNK)
            history = np.empty((todo, 2 * len(b.lam)))
            res_coef, n_terms = b.residual_series(self.residual_reach)
            k = advance(todo, dt, self.step, c.refresh_samples, self.tol, self.eta, b.lam,
                        b.dlam, b.g_plus, b.g_minus, b.trunc_lam, b.trunc_out, b.speeds,
                        self.coef_omega, self.omega, self.psi, sp[done:], self.tau, self.amax,
                        out[done:], shaft[done:], history, self.next_turn, events,
                        n_events, res_coef, n_terms, self.residual_reach)
            # The kept modes' share of the outputs, Re(C η), as one matrix product. (scipy's
            # dgemm could add it in place, ~15 % faster, but importing scipy.linalg costs
            # the node ~0.3-1 s of start-up.)
            out[done:done + k] += history[:k] @ b.output_gain
            if self.faults is not None and k and not self.faults.quiet(
                    self.step * dt, (self.step + k) * dt):
                self.faults.advance(k, self.step, history, shaft[done:done + k],
                                    out[done:done + k], b)
            if k == 0 and just_rebased:
                raise RuntimeError("simulator: rebase did not take (speed tolerance too small)")
            done += k
            self.step += k
            just_rebased = k < todo
            if just_rebased:
                prev = sp[done - 1] if done else self.setpoint
                self._rebase(sp[done], held=bool(np.all(sp[done] == prev)))
                rebases += 1
        if setpoints is not None:
            self.setpoint[:] = sp[-1]
        keyphasor = {}
        for r, name in enumerate(("lp", "hp")):
            times = events[r, :n_events[r]]
            back = self._backward_events(r, shaft[:, 2 * r], first)
            if len(back):
                times = np.sort(np.concatenate([times, back]))
            keyphasor[name] = (int(self.revolutions[r]), times.copy())
            self.revolutions[r] += len(times)
        displacement_um = out[:, :self.n_probe] * 1e6
        self._check_bounded(displacement_um, t0)
        probes_um = self.probes.condition(displacement_um, shaft[:, 0], shaft[:, 2])
        return SimBlock(t0=t0, dt=dt, first_sample=first, probes_um=probes_um,
                        forces_n=out[:, self.n_probe:], shaft=shaft, keyphasor=keyphasor,
                        rebases=rebases)

    # ------------------------------------------------------------ internals
    def _backward_events(self, r: int, angles: np.ndarray, first: int) -> np.ndarray:
        """Keyphasor times of shaft r where its angle falls through a multiple of 2π in
        this block (a shaft turning backward: counter-rotating HP), interpolated
        linearly between samples as the kernel does for rising angles."""
        if not len(angles):
            return np.empty(0)
        a = np.append(angles, self.psi[r])            # sample angles and the angle after
        if a.min() > self.next_back_turn[r]:
            return np.empty(0)
        out = []
        for k in np.nonzero(np.diff(a) < 0)[0]:
            while a[k + 1] <= self.next_back_turn[r] < a[k]:
                turn = self.next_back_turn[r]
                out.append((first + k + (a[k] - turn) / (a[k] - a[k + 1])) * self.dt)
                self.next_back_turn[r] -= 2 * math.pi
        return np.array(out)

    def _check_bounded(self, displacement_um: np.ndarray, t0: float) -> None:
        """Stop with the reason if a probe displacement in the block is beyond
        MAX_PROBE_DISPLACEMENT_M or not finite (NaN fails the comparison too). The
        bearing forces come from the same modal state, so a state gone non-finite shows
        here as well; one max and one min over a contiguous block: ~1 % of its cost."""
        limit = MAX_PROBE_DISPLACEMENT_M * 1e6
        if not displacement_um.size or max(displacement_um.max(), -displacement_um.min()) <= limit:
            return
        bad = ~(np.abs(displacement_um) <= limit)
        k, ch = np.unravel_index(int(np.argmax(bad)), bad.shape)    # the earliest sample
        value = float(displacement_um[k, ch]) * 1e-6
        what = f"probe {self.probe_names[ch]} = {value:.3g} m" + (
            f", beyond {MAX_PROBE_DISPLACEMENT_M:g} m" if math.isfinite(value) else "")
        self.diverged = (f"simulator: diverged at t = {t0 + k * self.dt:.4f} s: {what}; "
                         f"stopped before publishing the block (the model or its settings "
                         f"are unstable: check the rotor config and the simulator parameters)")
        raise SimulationDiverged(self.diverged)

    def _basis(self, target: np.ndarray, held: bool) -> ModalBasis:
        """The basis for the speeds ahead: up to `reach` from the current speeds towards
        the setpoint `target`, along the straight line (a speed law HP = r x LP stays on it).

        Centring the frozen gyroscopic matrix on the speeds ahead makes the speed error of
        the basis swing around zero instead of 0..tol. When the setpoint is held (the same
        as at the previous sample) and within reach, the basis is the exact one at the
        setpoint: steady running is then exact. Otherwise the speeds ahead are snapped to
        the lattice (spacing tol/2, so the node is within tol/2 + reach < tol of the
        current speeds: no instant re-trigger) whose exact bases are computed once per
        config and cached (basis_cache): a run-up does no eigen-solve once its nodes are.
        """
        reach = 0.9 * (self.tol[0] - 0.5 * self.lattice)
        gap = np.asarray(target, dtype=float) - self.omega
        largest = float(np.abs(gap).max())
        if held and largest <= reach:
            speeds = (float(target[0]), float(target[1]))
        else:
            ahead = self.omega + gap * min(1.0, reach / largest) if largest else self.omega
            speeds = lattice_speeds(ahead, self.lattice)
        basis = self.bases.get(speeds)
        # Kept modes are sampled: above Nyquist their samples would be aliases.
        nyquist = 0.5 * self.config.sample_rate_hz
        top = float(np.abs(basis.lam).max(initial=0.0)) / (2 * math.pi)
        if top > nyquist:
            raise ConfigError(
                f"simulator.modal_cutoff_hz = {self.config.modal_cutoff_hz or 0:g}: keeps the "
                f"{self.system.name} model's mode at {top:.6g} Hz, above the Nyquist frequency "
                f"{nyquist:g} Hz of sample_rate_hz = {self.config.sample_rate_hz:g}; set "
                f"modal_cutoff_hz between 1 and {nyquist:g} Hz or raise the sample rate")
        return basis

    def _rebase(self, target: np.ndarray, held: bool) -> None:
        x = self.basis.physical_state(self.eta)
        self.basis = self._basis(target, held)
        self.eta = self.basis.modal_state(x).astype(complex)
        self.rebases += 1
