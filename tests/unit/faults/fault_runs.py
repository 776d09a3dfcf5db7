"""Constant-speed runs of the simulator with one fault, for the fault tests."""

from __future__ import annotations

import numpy as np

from rig_nodes.faults import FaultSpec, check_spec
from rig_nodes.model import build_lumped, default_unbalances, load_rotor_config
from rig_nodes.sim import SimConfig, Simulator

FS = 20000.0


def lumped():
    cfg = load_rotor_config()
    return build_lumped(cfg), default_unbalances(cfg)


def dwell(kind: str | None, params: dict, f_lp: float, f_hp: float, seconds: float):
    """Probe displacements (n, 8) in µm at LP f_lp / HP f_hp (Hz) from rest, and the
    checked spec (None without a fault)."""
    system, unbalances = lumped()
    spec = check_spec(FaultSpec(kind, dict(params))) if kind else None
    w = (2 * np.pi * f_lp, 2 * np.pi * f_hp)
    sim = Simulator(system, unbalances, SimConfig(initial_speed=w),
                    faults=[spec] if spec else None)
    sim.set_setpoint(*w)
    n = round(seconds * FS)
    return sim.run(n).probes_um, spec


def blackman_harris(n: int) -> np.ndarray:
    """4-term Blackman-Harris window: side lobes below −92 dB, so a 10 µm 1x line leaks
    < 1e-8 µm onto a line 10 bins away."""
    x = 2 * np.pi * np.arange(n) / (n - 1)
    return 0.35875 - 0.48829 * np.cos(x) + 0.14128 * np.cos(2 * x) - 0.01168 * np.cos(3 * x)


def line_amplitudes(y: np.ndarray, times: np.ndarray, freqs) -> np.ndarray:
    """(n_freqs, n_channels) 0-pk amplitude of each line (Blackman-Harris window, its
    coherent gain)."""
    w = blackman_harris(len(times))
    ph = np.exp(-2j * np.pi * np.outer(freqs, times))
    return np.abs(2 * (ph * w) @ y / w.sum())


def split_lines(amplitudes: np.ndarray, floor: float = 1e-5):
    """(main, weak) masks over (lines, channels). A main line of a probe is one the probe
    sees well: at least 20 % of that line's largest amplitude over the probes and at
    least 0.1 % of the probe's largest line. A weak one is any other above `floor` of the
    run's largest line (lower ones are numerical dust, not compared)."""
    main = ((amplitudes >= 0.2 * amplitudes.max(axis=1, keepdims=True))
            & (amplitudes >= 1e-3 * amplitudes.max(axis=0, keepdims=True)))
    weak = ~main & (amplitudes >= floor * amplitudes.max())
    return main, weak
