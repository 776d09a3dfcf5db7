"""`crack`: a breathing transverse crack in the coupling or the HP shaft.

The cracked shaft is the lumped model's massless Euler-Bernoulli beam (`coupling`
C1-C2 on the LP rotor, `hp_shaft` D3-D4 on the HP rotor) with the crack's local
flexibility at a fraction `position` of its length (rig_nodes/model/breathing_crack.py):
a rotational hinge of compliance c_η (bending towards the crack) and c_ξ (along its
front) from the Papadopoulos-Dimarogonas integrals for a solid circular section of
diameter D with a crack of depth a = depth_ratio × D. Open, the beam's planar
stiffness in the crack's frame is K_open,η / K_open,ξ; closed, the healthy K_0.

The crack turns with its shaft, pointing at θ = Ψ + β (β: its angle from the
keyphasor mark). It breathes with the angle ψ = θ − φ_t between it and the fibre the
rotor's weight stretches at its section (φ_t from the curvature of the healthy
static deflection there: weight dominance), the open fraction f(ψ) being Mayes &
Davies's (1 + cos ψ)/2 or Gasch's switch (open while cos ψ > 0, spread over
|cos ψ| < 0.05). In the element's
coordinates (both ends' y, z, θy, θz) the fault adds the stiffness the crack takes
away, evaluated at the absolute deflection (static + dynamic):

    f = f(ψ) Rᵀ(θ) [ΔK_η ⊕ ΔK_ξ] R(θ) (u_s + u),    ΔK = K_0 − K_open

A hinge in series takes away a rank-one stiffness per plane, ΔK = κ m mᵀ with m the
beam's bending moment at the crack section per unit end displacement, so the fault
acts through two coordinates only, the bending moments (M_y, M_z) at the section
(rows = m applied to each plane of the element), and its generalised forces are the
hinge rotations Rᵀ diag(f κ_η, f κ_ξ) R (M_s + M) (four times less work per step
than the element's eight DOFs).

Signature: 1x, 2x, 3x of the cracked shaft (the switch also 4x, 5x ...: odd and even
harmonics), resonances in a run-up where 2x and 3x cross a mode, i.e. at 1/2 and 1/3
of a critical speed; the 1x changes with the crack's angle to the unbalance.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from rig_nodes import validation as v
from rig_nodes.errors import ConfigError
from rig_nodes.faults.model import FaultForce, FaultKind
from rig_nodes.faults.registry import register
from rig_nodes.faults.spec import Param
from rig_nodes.model.breathing_crack import (
    BREATHING_MODELS,
    GASCH,
    MAX_DEPTH_RATIO,
    STEEL_E,
    SWITCH_WIDTH,
    crack_compliance,
    crack_force,
    hinge_loss_factor,
    moment_rows,
    solid_radius,
    tension_direction,
)
from rig_nodes.model.elements import BeamConnector
from rig_nodes.model.gravity import STANDARD_GRAVITY, static_deflection

CODE = 6
SHAFTS = {"coupling": "LP", "hp_shaft": "HP"}       # element name -> rotor that spins it
PARAMS = (
    Param("shaft", "", "coupling", "cracked shaft: the D1-D2 coupling (LP) or the HP shaft "
          "D3-D4", choices=tuple(SHAFTS)),
    Param("depth_ratio", "1", 0.25, "crack depth / shaft diameter a/D", 0.0, MAX_DEPTH_RATIO),
    Param("position", "1", 0.5, "crack section as a fraction of the shaft length from its "
          "front end (C1, D3)", 0.0, 1.0),
    Param("angle_deg", "deg", 0.0, "crack direction from the keyphasor mark, spin direction",
          -360.0, 360.0),
    Param("breathing", "", "mayes", "breathing law: mayes (cosine, Mayes & Davies 1984) or "
          "gasch (open/closed switch, Gasch 1993)", choices=tuple(BREATHING_MODELS)),
    Param("diameter_mm", "mm", 0.0, "shaft diameter at the crack; 0 = the solid steel "
          "section of the shaft's EI", 0.0, 2000.0),
    Param("gravity_m_s2", "m/s^2", STANDARD_GRAVITY, "gravity loading the rotor (along -z): "
          "its sag opens the crack; 0 = no static deflection (the crack still breathes "
          "with the shaft angle, from the -z side)", 0.0, 100.0),
)
# layout of the force function's numbers
_ROTOR, _BETA, _PHI_T, _MODEL, _MS, _KAPPA = 0, 1, 2, 3, 4, 6
N_VALUES = 8


def validate(params: dict, where: str) -> None:
    if params["diameter_mm"] and params["diameter_mm"] < 1.0:
        raise v.fail(f"{where}.diameter_mm", params["diameter_mm"],
                     "must be 0 (from the shaft's EI) or at least 1 mm")


@njit(cache=True)
def force(p, state, t, u, v, psi, omega, wdot, out):
    theta = psi[int(p[_ROTOR])] + p[_BETA]
    c = math.cos(theta - p[_PHI_T])
    if p[_MODEL] == GASCH:
        f = min(1.0, max(0.0, 0.5 + c / (2.0 * SWITCH_WIDTH)))
    else:
        f = 0.5 * (1.0 + c)
    out[0], out[1] = crack_force(u[0] + p[_MS], u[1] + p[_MS + 1], theta, f, p[_KAPPA],
                                 p[_KAPPA + 1])


def shaft_element(system, name: str, where: str = "crack") -> BeamConnector:
    for el in system.elements:
        if isinstance(el, BeamConnector) and el.name == name:
            return el
    # The FE model's shafts are thin tubes (d_i/d_o = 0.9): the local flexibility used
    # here is that of a crack in a solid section.
    raise ConfigError(f"{where}.shaft = {name!r}: the {system.name} model has no {name} beam "
                      f"element; the crack (a solid section's local flexibility) acts on "
                      f"the lumped model's beams: use the lumped model")


def values(system, params: dict, where: str = "crack") -> np.ndarray:
    el = shaft_element(system, params["shaft"], where)
    rows = moment_rows(el.EI, el.length, params["position"] * el.length) @ el.transform(
        system.n_dof)
    L, EI = el.length, el.EI
    radius = (0.5e-3 * params["diameter_mm"] if params["diameter_mm"]
              else solid_radius(EI, STEEL_E))
    c_eta, c_xi = crack_compliance(params["depth_ratio"], radius, STEEL_E)
    position = params["position"] * L
    g = params["gravity_m_s2"]
    # the tension side: from the weight's sag (any g > 0 gives the same direction);
    # the moment at the section is EI times its curvature
    m_sag = rows @ static_deflection(system, g if g > 0 else STANDARD_GRAVITY)
    phi_t = tension_direction(m_sag[0], m_sag[1])
    m_s = m_sag if g > 0 else np.zeros(2)
    return np.array([0.0 if SHAFTS[params["shaft"]] == "LP" else 1.0,
                     math.radians(params["angle_deg"]), phi_t,
                     float(BREATHING_MODELS[params["breathing"]]), m_s[0], m_s[1],
                     hinge_loss_factor(EI, L, position, c_eta),
                     hinge_loss_factor(EI, L, position, c_xi)])


def build(system, params: dict, where: str) -> FaultForce:
    el = shaft_element(system, params["shaft"], where)
    rows = moment_rows(el.EI, el.length, params["position"] * el.length) @ el.transform(
        system.n_dof)
    # all modes: the loss acts through the shaft's own bending, whose modes (the HP
    # shaft's at 1 and 2.4 kHz) lie above the simulator's modal cutoff
    return FaultForce(rows, values(system, params, where), all_modes=True)


KIND = register(FaultKind(
    name="crack", code=CODE,
    summary="breathing transverse crack in the coupling or the HP shaft: depth, position, "
            "breathing law (Mayes cosine or Gasch switch), opened by the rotor's sag",
    params=PARAMS, build=build, validate=validate, force=force,
    source="Papadopoulos & Dimarogonas (1987) J. Sound Vib. 117 (local flexibility); Mayes & "
           "Davies (1984) J. Vib. Acoust. 106 (cosine breathing); Gasch (1993) J. Sound Vib. "
           "160 (switching crack); Tada, Paris & Irwin (1973)",
    signature="1x, 2x, 3x of the cracked shaft; 2x and 3x resonances at 1/2 and 1/3 of a "
              "critical speed in a run-up"))
