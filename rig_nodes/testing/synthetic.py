"""Synthetic order signals with known truth, for tests and benchmarks.

Everything is closed form: shaft angles of linear speed ramps and the exact
steady-state unbalance response of a single-DOF oscillator along the ramp.
"""

from __future__ import annotations

import math

import numpy as np


def ramp_angle(t: np.ndarray, f0_hz: float, f1_hz: float, duration_s: float) -> np.ndarray:
    """Psi(t) (rad) of a shaft whose rotation frequency ramps linearly f0 -> f1 over
    `duration_s` (and keeps ramping after): Psi = 2 pi (f0 t + (f1 - f0) t^2 / (2 T))."""
    rate = (f1_hz - f0_hz) / duration_s
    return 2.0 * math.pi * (f0_hz * t + 0.5 * rate * t * t)


def ramp_speed(t: np.ndarray, f0_hz: float, f1_hz: float, duration_s: float) -> np.ndarray:
    """dPsi/dt (rad/s) of `ramp_angle`."""
    return 2.0 * math.pi * (f0_hz + (f1_hz - f0_hz) / duration_s * t)


def sdof_unbalance_response(omega: np.ndarray, omega_n: float, zeta: float,
                            amplitude: float, beta_rad: float = 0.0) -> np.ndarray:
    """Complex 0-pk amplitude ``A r^2 e^{i beta} / (1 - r^2 + 2 i zeta r)``, r = omega/omega_n:
    the steady-state response of m x'' + c x' + k x = U omega^2 cos(Psi + beta)
    with A = U / m (the high-speed asymptote)."""
    r = np.asarray(omega, dtype=float) / omega_n
    return amplitude * r * r * np.exp(1j * beta_rad) / (1.0 - r * r + 2j * zeta * r)


def sdof_peak_ratio(zeta: float) -> float:
    """Speed ratio of the amplitude peak of `sdof_unbalance_response`: 1/sqrt(1 - 2 zeta^2)."""
    return 1.0 / math.sqrt(1.0 - 2.0 * zeta * zeta)


def harmonic(angle: np.ndarray, order: int, amplitude: np.ndarray | complex) -> np.ndarray:
    """Re(a e^{i n Psi}) = |a| cos(n Psi + arg a)."""
    return np.real(amplitude * np.exp(1j * order * angle))
