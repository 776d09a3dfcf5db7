"""Is a built model a rotor of this rig's class? A check on its natural frequencies.

Every config value has its own plausible range (config.py), but values in range
can still combine into an absurd rotor: the stiffest supports under the lightest
discs ring at hundreds of kHz, the softest under the heaviest sag by metres. And
the eigen-solvers need the modes to be resolvable together: `modal.eigen_batch`
tells oscillatory modes by Im(λ) > 1e-9 max|λ|, so a spread of 1e9 between the
softest and the stiffest mode silently loses the low ones (the IndexError of
Campbell diagrams of such models). `build_model` runs this on every model.

Undamped standstill frequencies from K φ = ω² M φ (symmetric: exact and cheap,
numpy only, so the nodes' start-up does not import scipy).
"""

from __future__ import annotations

import math

import numpy as np

from rig_nodes.errors import ConfigError
from rig_nodes.model.system import RotorSystem

# Highest speed the model commands accept (--lp-rpm, --lp-max, calibration targets):
# above any aero-engine spool (HP ~ 20,000 r/min) and small turbomachinery.
MAX_RPM = 1.0e5
# First natural frequency of a laboratory or aero-engine rotor: 1 Hz is a static
# sag g/ω² of 25 cm (no support carries a rotor so softly); 10 kHz is 600,000 r/min,
# six times the fastest speed any command accepts (100,000 r/min): such a rotor has
# no critical speed a rig of this class can reach. Real ones: 10 Hz .. 1 kHz.
FIRST_MODE_HZ = (1.0, 1.0e4)
# Largest ratio of the highest to the lowest natural frequency of the matrices the
# solvers work on (the lumped model: ~40; the FE model: ~400 reduced, 2.4e5 full,
# 1.3e6 at 200 nodes per rotor). Above, low modes lose digits and then vanish.
MAX_SPREAD = 1.0e7


def natural_frequencies_hz(system: RotorSystem) -> np.ndarray:
    """Undamped standstill natural frequencies (Hz, ascending) of the solver matrices."""
    m = system.solver_matrices()
    for name in ("M", "K", "C"):
        if not np.all(np.isfinite(getattr(m, name))):
            raise ConfigError(f"{system.name} model: the {name} matrix is not finite")
    try:
        lower = np.linalg.cholesky(0.5 * (m.M + m.M.T))
    except np.linalg.LinAlgError:
        raise ConfigError(f"{system.name} model: the mass matrix is not positive definite "
                          f"(a disc without mass or inertia?)") from None
    inv = np.linalg.inv(lower)
    w2 = np.linalg.eigvalsh(inv @ (0.5 * (m.K + m.K.T)) @ inv.T)
    if not w2[0] > 0:
        raise ConfigError(f"{system.name} model: the stiffness matrix is not positive "
                          f"definite (smallest eigenvalue {w2[0]:.3g}): the rotor is not held "
                          f"by its supports")
    return np.sqrt(w2) / (2 * math.pi)


def check_modes(system: RotorSystem, source: str = "") -> np.ndarray:
    """Raise ConfigError (one line, with the numbers) for an absurd rotor; returns the
    natural frequencies (Hz)."""
    where = f"{source}: {system.name} model" if source else f"{system.name} model"
    f = natural_frequencies_hz(system)
    low, high = FIRST_MODE_HZ
    if f[0] > high:
        raise ConfigError(
            f"{where}: the lowest natural frequency is {f[0]:.4g} Hz ({f[0] * 60:.4g} r/min), "
            f"above {high:g} Hz: the parameters, each in its range, combine into a rotor far "
            f"too stiff or too light for its masses (check stiffnesses, masses and inertias "
            f"and their units)")
    if f[0] < low:
        sag = 9.81 / (2 * math.pi * f[0]) ** 2
        raise ConfigError(
            f"{where}: the lowest natural frequency is {f[0]:.4g} Hz, below {low:g} Hz: a "
            f"static sag g/w^2 of {sag:.3g} m; the supports could not carry the rotor (check "
            f"stiffnesses, masses and their units)")
    spread = f[-1] / f[0]
    if spread > MAX_SPREAD:
        raise ConfigError(
            f"{where}: natural frequencies from {f[0]:.4g} Hz to {f[-1]:.4g} Hz, a spread of "
            f"{spread:.3g}; above {MAX_SPREAD:g} the eigen-solvers lose the low modes (an "
            f"element far stiffer than the rest, or a light disc on stiff supports; for the "
            f"FE model: fewer nodes or reduction_modes > 0)")
    return f
