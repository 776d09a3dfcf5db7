"""`coupling_misalignment`: parallel and angular offset of the D1-D2 coupling.

Model of Li & Yu (2001) for a misaligned (gear/flexible) coupling, after
Gibbons (1976) and Xu & Marangoni (1994): with the two hubs offset, the
coupling centre is forced round a circle of diameter ΔE at twice the shaft
speed, so its mass m_c pushes on the hubs with

    F_y = 2 m_c ΔE Ω² cos(2Ψ + 2δ),   F_z = 2 m_c ΔE Ω² sin(2Ψ + 2δ),
    ΔE = Δ_parallel + (L_c / 2) tan α,

shared equally by the coupling ends C1 (fan side) and C2 (LPT side); L_c is
the coupling length, α the angular offset, δ the direction of the offset in
the y-z plane, Ω, Ψ the LP speed and angle. The forcing is at 2x LP only
(the model's), growing with Ω²; any higher harmonics in the response come
from other nonlinearities in the run (rub, looseness).
Sources: Li, M., Yu, L. (2001) "Analysis of the coupled lateral torsional
vibration of a rotor-bearing system with a misaligned gear coupling", J. Sound
Vib. 243(2) 283-300; Xu, M., Marangoni, R.D. (1994) "Vibration analysis of a
motor-flexible coupling-rotor system subject to misalignment and unbalance",
J. Sound Vib. 176(5) 663-679; Gibbons, C.B. (1976) "Coupling misalignment
forces", Proc. 5th Turbomachinery Symposium.
Signature: a 2xLP line (forward whirl), strongest where 2xLP crosses a mode.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from rig_nodes.faults.model import FaultForce, FaultKind
from rig_nodes.faults.points import coupling_length, radial_rows
from rig_nodes.faults.registry import register
from rig_nodes.faults.spec import Param

CODE = 2
PARAMS = (
    Param("parallel_um", "um", 200.0, "parallel (radial) offset of the hubs", 0.0, 5000.0),
    Param("angular_deg", "deg", 0.0, "angular offset of the hub axes", 0.0, 5.0),
    Param("direction_deg", "deg", 0.0, "direction of the offset in the y-z plane, from +y",
          -360.0, 360.0),
    Param("coupling_mass_kg", "kg", 2.0, "mass of the coupling sleeve m_c", 0.01, 100.0),
)


@njit(cache=True)
def force(p, state, t, u, v, psi, omega, wdot, out):
    a = 2.0 * (psi[0] + p[1])
    f = p[2] * omega[0] * omega[0]        # ½ · 2 m_c ΔE Ω² per end
    fy, fz = f * math.cos(a), f * math.sin(a)
    out[0] = fy
    out[1] = fz
    out[2] = fy
    out[3] = fz


def build(system, params: dict, where: str) -> FaultForce:
    rows = np.vstack([radial_rows(system, "C1", where), radial_rows(system, "C2", where)])
    offset = params["parallel_um"] * 1e-6 + 0.5 * coupling_length(system) * math.tan(
        math.radians(params["angular_deg"]))
    return FaultForce(rows, np.array([offset, math.radians(params["direction_deg"]),
                                      params["coupling_mass_kg"] * offset]),
                      uses_displacement=False)


KIND = register(FaultKind(
    name="coupling_misalignment", code=CODE,
    summary="parallel + angular offset of the D1-D2 coupling: 2x LP forcing (Li & Yu 2001)",
    params=PARAMS, build=build, force=force,
    source="Li & Yu (2001) J. Sound Vib. 243(2); Xu & Marangoni (1994) J. Sound Vib. 176(5); "
           "Gibbons (1976)",
    signature="2xLP line, forward, growing with speed squared; peaks where 2xLP crosses a "
              "mode"))
