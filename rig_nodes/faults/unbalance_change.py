"""`unbalance_change`: a step change of unbalance on a disc (blade loss).

At ``start_s`` an unbalance U (kg·m) at heavy-spot angle β (from the keyphasor
mark, in the spin direction) appears on the disc, in addition to the rig's
unbalance: the force of the lost mass, with its angular-acceleration term (the
same law as the rig's unbalance, rig_nodes/model/unbalance.py),

    F_y = U Re(w),  F_z = U Im(w),  w = (Ω² − iΩ̇) e^{i(Ψ + β)},

Ω, Ψ the speed and angle of the disc's shaft. The transient is the rotor's own:
the step excites the modes, which ring down to the new 1x steady state.
Source: blade-loss modelling as a sudden unbalance, e.g. Sinha, S.K. (2004)
"Dynamic characteristics of a flexible bladed-rotor with Coulomb damping due to
tip-rub", J. Sound Vib. 273; API 684 (unbalance as 1x forcing).
Signature: a step of the 1x amplitude and phase of that shaft's order at
``start_s`` with a transient at the natural frequencies.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from rig_nodes.faults.model import FaultForce, FaultKind
from rig_nodes.faults.points import radial_rows
from rig_nodes.faults.registry import register
from rig_nodes.faults.spec import Param

CODE = 1
PARAMS = (
    Param("disc", "", "D1", "disc (or other named point) that loses the mass; its rotor's "
          "speed drives the force", choices=()),
    Param("amount_g_mm", "g*mm", 100.0, "unbalance added at start_s (mass x radius)", 0.0,
          1.0e6),
    Param("phase_deg", "deg", 0.0, "heavy-spot angle from the keyphasor mark, spin direction",
          -360.0, 360.0),
)


@njit(cache=True)
def force(p, state, t, u, v, psi, omega, wdot, out):
    r = int(p[0])
    angle = psi[r] + p[2]
    c, s = math.cos(angle), math.sin(angle)
    w2 = omega[r] * omega[r]
    out[0] = p[1] * (w2 * c + wdot[r] * s)
    out[1] = p[1] * (w2 * s - wdot[r] * c)


def build(system, params: dict, where: str) -> FaultForce:
    name = params["disc"]
    rows = radial_rows(system, name, f"{where}.disc")
    rotor = system.discs[name].rotor if name in system.discs else "LP"
    return FaultForce(rows, np.array([0.0 if rotor == "LP" else 1.0,
                                      params["amount_g_mm"] * 1e-6,
                                      math.radians(params["phase_deg"])]),
                      uses_displacement=False)


KIND = register(FaultKind(
    name="unbalance_change", code=CODE,
    summary="step change of unbalance on a disc at start_s (blade loss), with its transient",
    params=PARAMS, build=build, force=force,
    source="sudden unbalance (blade loss), e.g. Sinha (2004) J. Sound Vib. 273; API 684",
    signature="1x amplitude/phase step of the disc's shaft order at start_s; transient at "
              "the natural frequencies"))
