"""`support_looseness`: a support with a gap (piecewise stiffness).

The support's spring k_s (its ky, kz from the model, found by name) acts only
once a gap δ is closed; inside the gap a residual stiffness ratio·k_s holds
the rotor. A side load F (gravity, a gear or a seal force), of magnitude
``preload_n`` in direction ``preload_angle_deg``, pushes the journal into
the gap. Per axis, with u the support point's displacement, the support force
g(u) = k_r u for |u| <= δ and k_s u − (k_s − k_r) δ sign(u) beyond (continuous,
k_r = ratio · k_s); the model already holds −k_s u, so the fault adds

    f = k_s u − g(u) + F.

Sources: Goldman, P., Muszynska, A. (1991) "Analytical and experimental
simulation of loose pedestal dynamic effects on a rotating machine vibrational
response", ASME DE-Vol. 35 11-17; Muszynska, A., Goldman, P. (1995) "Chaotic
responses of unbalanced rotor/bearing/stator systems with looseness or rubs",
Chaos Solitons Fractals 5(9) 1683-1704; Ehrich, F.F. (1988) "High order
subharmonic response of high speed rotors in bearing clearance", J. Vib.
Acoust. 110 9-16.
The kink is integrated with sub-steps (sqrt((k_s − k_r)/m) Δt/substeps <= 0.02).
Signature: harmonics 2x, 3x (the kinked spring) while the 1x orbit opens and
closes the gap, and a 1/2x sub-harmonic (the defaults: the fan support B1 free
within a 5 um gap, a 5 N side load; above about 5000 r/min LP).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from rig_nodes.errors import ConfigError
from rig_nodes.faults.model import FaultForce, FaultKind
from rig_nodes.faults.points import effective_mass, radial_rows
from rig_nodes.faults.registry import register
from rig_nodes.faults.spec import Param
from rig_nodes.model.elements import GroundSupport

CODE = 4
PARAMS = (
    Param("support", "", "B1", "ground support that has come loose"),
    Param("gap_um", "um", 5.0, "gap δ before the support spring takes load", 0.1, 5000.0),
    Param("stiffness_ratio", "1", 0.0, "stiffness inside the gap / support stiffness", 0.0,
          1.0),
    Param("preload_n", "N", 5.0, "side load on the rotor at the support", 0.0, 1.0e5),
    Param("preload_angle_deg", "deg", -90.0, "direction of the side load, from +y (-90: -z)",
          -360.0, 360.0),
)


@njit(cache=True)
def force(p, state, t, u, v, psi, omega, wdot, out):
    gap, ratio = p[0], p[1]
    for axis in range(2):
        ks = p[2 + axis]
        x = u[axis]
        if x > gap:
            f = (ks - ratio * ks) * gap
        elif x < -gap:
            f = -(ks - ratio * ks) * gap
        else:
            f = (ks - ratio * ks) * x
        out[axis] = f + p[4 + axis]


def build(system, params: dict, where: str) -> FaultForce:
    name = params["support"]
    support = next((el for el in system.elements
                    if isinstance(el, GroundSupport) and el.name == name), None)
    if support is None:
        names = [el.name for el in system.elements if isinstance(el, GroundSupport)]
        raise ConfigError(f"{where}.support = {name!r}: no such ground support on the "
                          f"{system.name} model; allowed: {', '.join(names)}")
    rows = radial_rows(system, name, f"{where}.support")
    a = math.radians(params["preload_angle_deg"])
    f = params["preload_n"]
    return FaultForce(rows, np.array([params["gap_um"] * 1e-6, params["stiffness_ratio"],
                                      support.ky, support.kz, f * math.cos(a),
                                      f * math.sin(a)]),
                      stiff_rate=math.sqrt(max(support.ky, support.kz)
                                           * (1.0 - params["stiffness_ratio"])
                                           / effective_mass(system, rows)))


KIND = register(FaultKind(
    name="support_looseness", code=CODE,
    summary="a ground support with a gap and a side load (piecewise stiffness)",
    params=PARAMS, build=build, force=force,
    source="Goldman & Muszynska (1991) ASME DE-35; Muszynska & Goldman (1995) Chaos Solitons "
           "Fractals 5(9); Ehrich (1988) J. Vib. Acoust. 110",
    signature="1/2x sub-harmonic and harmonics 2x, 3x while the orbit opens and closes "
              "the gap"))
