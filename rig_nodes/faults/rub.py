"""`rub`: a disc (or a probe plane) against the casing.

The casing is a rigid ring of radial clearance δ whose centre sits at
(c_y, c_z) from the rotor's bearing line. With e = u − c the rotor's
displacement from the casing centre and r = |e|, contact when r > δ:

    F_n = k_c (r − δ),  n = e / r,  t = (−n_z, n_y)
    F = −F_n n − μ F_n t

(penalty contact of stiffness k_c and Coulomb friction μ; the friction is
taken against the spin: the surface speed Ω R of a rotor spinning from +y to
+z exceeds the whirl speed at the contact, so the sliding direction is +t.)
The contact is integrated with sub-steps (sqrt(k_c/m) Δt/substeps <= 0.02,
m the effective mass at the point).
A casing offset from the rotor centre gives a partial rub (contact over part
of each revolution); with no offset and a whirl larger than the clearance
the rotor stays in contact: full annular rub, whose friction drives backward
whirl.
Sources: Muszynska, A. (1989) "Rotor-to-stationary element rub-related
vibration phenomena in rotating machinery", Shock Vib. Digest 21(3) 3-11;
Beatty, R.F. (1985) "Differentiating rotor response due to radial rubbing",
J. Vib. Acoust. 107 151-160; Choy, F.K., Padovan, J. (1987) "Non-linear
transient analysis of rotor-casing rub events", J. Sound Vib. 113(3) 529-545.
Signature: super-harmonics (2x, 3x, ...) from the intermittent contact; a 1/2x
sub-harmonic when running near twice a critical speed (partial rub); backward
whirl in full annular rub.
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

CODE = 3
PARAMS = (
    Param("at", "", "D2", "disc or probe plane (probe:D2) that touches the casing"),
    Param("clearance_um", "um", 30.0, "radial clearance δ to the casing", 1.0, 10000.0),
    Param("stiffness_n_per_m", "N/m", 2.0e6, "contact stiffness k_c", 1.0e3, 1.0e9),
    Param("friction", "1", 0.1, "Coulomb friction coefficient μ", 0.0, 1.0),
    Param("offset_um", "um", 25.0, "casing centre offset from the bearing line (partial rub; "
          "0: concentric, full annular rub once the whirl exceeds the clearance)",
          0.0, 10000.0),
    Param("offset_angle_deg", "deg", 0.0, "direction of the casing offset, from +y", -360.0,
          360.0),
)


@njit(cache=True)
def force(p, state, t, u, v, psi, omega, wdot, out):
    ey, ez = u[0] - p[3], u[1] - p[4]
    r = math.sqrt(ey * ey + ez * ez)
    if r <= p[0]:
        out[0] = 0.0
        out[1] = 0.0
        return
    fn = p[1] * (r - p[0])
    ny, nz = ey / r, ez / r
    out[0] = -fn * (ny - p[2] * nz)
    out[1] = -fn * (nz + p[2] * ny)


def build(system, params: dict, where: str) -> FaultForce:
    rows = radial_rows(system, params["at"], f"{where}.at")
    if params["offset_um"] >= params["clearance_um"]:
        raise ConfigError(f"{where}.offset_um = {params['offset_um']!r}: must be < "
                          f"clearance_um = {params['clearance_um']:g} um (else the rotor "
                          f"starts inside the casing)")
    c = params["offset_um"] * 1e-6
    a = math.radians(params["offset_angle_deg"])
    k = params["stiffness_n_per_m"]
    return FaultForce(rows, np.array([params["clearance_um"] * 1e-6, k, params["friction"],
                                      c * math.cos(a), c * math.sin(a)]),
                      stiff_rate=math.sqrt(k / effective_mass(system, rows)))


KIND = register(FaultKind(
    name="rub", code=CODE,
    summary="disc or probe plane against the casing: clearance, contact stiffness, friction "
            "(partial and full annular rub)",
    params=PARAMS, build=build, force=force,
    source="Muszynska (1989) Shock Vib. Digest 21(3); Beatty (1985) J. Vib. Acoust. 107; "
           "Choy & Padovan (1987) J. Sound Vib. 113(3)",
    signature="super-harmonics 2x, 3x; 1/2x near twice a critical speed (partial rub); "
              "backward whirl in full annular rub"))
