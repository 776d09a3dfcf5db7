"""`intershaft_bearing`: B4 as a rolling-element bearing (clearance, Hertz contact, cage).

The healthy model's B4 is a linear spring (k_y, k_z) on the LP − HP relative motion
Δ at the bearing plane. This fault replaces the spring by the ball set of
rig_nodes/model/rolling_bearing.py: n rolling elements of diameter d on the pitch
diameter D, radial clearance γ, Hertz contact F = C_b δ^e per element (e = 3/2 ball,
10/9 roller), the inner ring on one shaft and the outer ring on the other, the cage at

    φ_cage = ½ [(1 − ρ) Ψ_inner + (1 + ρ) Ψ_outer],   ρ = (d/D) cos α

(pure rolling on both races; Ψ the shaft angles). The bearing carries the rotor's
weight: the law is evaluated at the absolute relative displacement Δ_s + Δ, with Δ_s
that of the healthy rotor's static equilibrium under gravity (rig_nodes/model/gravity.py),
so in the coordinate Δ = (y, z)_LP − (y, z)_HP at B4 the fault adds

    f = K_lin (Δ_s + Δ) + s F(s (Δ_s + Δ), φ_cage),   s = +1 inner ring on LP, −1 on HP

(the linear spring taken out, the contact force of the ball set put in; F is the
force on the inner ring). The angular stiffness and the damping of B4 stay.

Default contact constant: 1.45e8 N/m^1.5 makes the bearing's tangent stiffness along
the load line at the rotor's weight (50 N through B4, 31 µm deflection with the 5 µm
clearance) 2.99e6 N/m, the calibrated healthy k_z, so the critical speeds stay close
to Table 1's; across the load line the ball set is softer (1.6e6 N/m: only the
loaded zone carries). A bare steel ball bearing of this size is stiffer (Harris:
C_b ~ 1e10 N/m^1.5); the rig's B4 includes its housing.

Signature (docs/faults.md): the varying-compliance line n |ω_cage − ω_load| (a fixed
load: n ω_cage) and its combinations with the rotor lines; LP/HP combination lines
a·LP + b·HP (1xHP − 1xLP, 2xLP, 1xLP + 1xHP, ...) from the contact nonlinearity mixing
the two unbalance responses; sub-harmonics when the clearance opens.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from rig_nodes import validation as v
from rig_nodes.faults.model import FaultForce, FaultKind
from rig_nodes.faults.points import effective_mass
from rig_nodes.faults.registry import register
from rig_nodes.faults.spec import Param
from rig_nodes.model.elements import InterShaftBearing
from rig_nodes.model.gravity import STANDARD_GRAVITY, static_deflection
from rig_nodes.model.rolling_bearing import (
    BALL_EXPONENT,
    ROLLER_EXPONENT,
    contact_force,
    pitch_ratio,
    radial_stiffness,
)

CODE = 5
BEARING = "B4"
EXPONENTS = {"ball": BALL_EXPONENT, "roller": ROLLER_EXPONENT}
DEFAULT_CONTACT_STIFFNESS = 1.45e8      # N/m^e, see the module docstring
PARAMS = (
    Param("clearance_um", "um", 5.0, "radial clearance γ of each rolling element in the "
          "centred bearing", 0.0, 500.0),
    Param("elements", "1", 12, "number of rolling elements n", 3, 64, integer=True),
    Param("element_diameter_mm", "mm", 7.94, "ball (roller) diameter d", 0.5, 200.0),
    Param("pitch_diameter_mm", "mm", 54.0, "pitch diameter D of the element centres",
          2.0, 2000.0),
    Param("contact_angle_deg", "deg", 0.0, "contact angle α", 0.0, 45.0),
    Param("contact_stiffness", "N/m^e", DEFAULT_CONTACT_STIFFNESS, "Hertz constant C_b of one "
          "element on both races (load = C_b δ^e)", 1.0e5, 1.0e12),
    Param("contact", "", "ball", "ball (e = 3/2, point contact) or roller (e = 10/9, line "
          "contact)", choices=tuple(EXPONENTS)),
    Param("inner_ring", "", "LP", "shaft carrying the inner ring (the outer ring is on the "
          "other)", choices=("LP", "HP")),
    Param("gravity_m_s2", "m/s^2", STANDARD_GRAVITY, "gravity loading the rotor (along -z); "
          "0 = the ball set carries only the dynamic loads", 0.0, 100.0),
)


def validate(params: dict, where: str) -> None:
    d, big = params["element_diameter_mm"], params["pitch_diameter_mm"]
    n = params["elements"]
    if d >= big:
        raise v.fail(f"{where}.element_diameter_mm", d,
                     f"must be < pitch_diameter_mm = {big:g} mm")
    # the elements must fit on the pitch circle: n d <= π D (touching)
    if n * d > math.pi * big:
        raise v.fail(f"{where}.elements", n, f"at most {int(math.pi * big / d)} elements of "
                     f"{d:g} mm fit on a {big:g} mm pitch circle")


@njit(cache=True)
def force(p, state, t, u, v, psi, omega, wdot, out):
    sign = p[0]
    dy = u[0] + p[8]
    dz = u[1] + p[9]
    if sign > 0:
        psi_in, psi_out = psi[0], psi[1]
    else:
        psi_in, psi_out = psi[1], psi[0]
    phi = 0.5 * ((1.0 - p[1]) * psi_in + (1.0 + p[1]) * psi_out)
    fy, fz = contact_force(sign * dy, sign * dz, phi, int(p[2]), p[3], p[4], p[5])
    out[0] = p[6] * dy + sign * fy
    out[1] = p[7] * dz + sign * fz


def bearing_element(system) -> InterShaftBearing:
    for el in system.elements:
        if isinstance(el, InterShaftBearing) and el.name == BEARING:
            return el
    raise ValueError(f"the {system.name} model has no inter-shaft bearing {BEARING}")


def values(system, params: dict) -> np.ndarray:
    """The force function's numbers (SI), in its order."""
    el = bearing_element(system)
    n = system.n_dof
    rows = el.transform(n)[:2]
    g = params["gravity_m_s2"]
    ds = rows @ static_deflection(system, g) if g > 0 else np.zeros(2)
    rho = pitch_ratio(params["element_diameter_mm"], params["pitch_diameter_mm"],
                      math.radians(params["contact_angle_deg"]))
    return np.array([1.0 if params["inner_ring"] == "LP" else -1.0, rho,
                     float(params["elements"]), params["clearance_um"] * 1e-6,
                     params["contact_stiffness"], EXPONENTS[params["contact"]], el.ky, el.kz,
                     ds[0], ds[1]])


def build(system, params: dict, where: str) -> FaultForce:
    el = bearing_element(system)
    rows = el.transform(system.n_dof)[:2]
    p = values(system, params)
    # The ball set's own rate in the relative coordinate: its tangent stiffness at the
    # static load (or B4's, if stiffer) over the reduced mass of the two rings (2.1 kg),
    # 1.2e3 rad/s. The integrator's rule (rate x sub-step <= 0.02) is for contacts whose
    # force has a kink, which make the scheme first order there; the Hertz law is C¹
    # at every contact (F ∝ δ^1.5: force and slope vanish together), so the scheme stays
    # second order and half that rate suffices: 2 sub-steps at 20 kHz put every main
    # line within 0.13 % of DOP853 (1: 0.41 %, 4: 0.04 %; the error falls as h²).
    load = math.hypot(p[8], p[9]) * max(el.ky, el.kz)
    k = max(radial_stiffness(load, int(p[2]), p[3], p[4], p[5]) if load > 0 else 0.0,
            el.ky, el.kz)
    m = effective_mass(system, rows)
    # all modes: the VC line (n x cage, 0.7 kHz at 3000 r/min) sits among the modes
    # the simulator carries quasi-statically (B1's at 0.71 kHz)
    return FaultForce(rows, p, stiff_rate=0.5 * math.sqrt(k / m), all_modes=True)


KIND = register(FaultKind(
    name="intershaft_bearing", code=CODE,
    summary="B4 as a rolling-element bearing: clearance, Hertz contact of each element, cage "
            "turning with both rings (varying compliance, LP/HP combination lines)",
    params=PARAMS, build=build, validate=validate, force=force,
    source="Harris & Kotzalas (2006) Rolling Bearing Analysis; Fukata et al. (1985) Bull. "
           "JSME 28; Sunnersjö (1978) J. Sound Vib. 58; Harsha (2005) Mech. Syst. Signal "
           "Process. 19",
    signature="varying-compliance line n x cage speed (both rings turning); combination "
              "lines a xLP + b xHP (1xHP-1xLP, 1xLP+1xHP, 2xLP, 2xHP)"))
