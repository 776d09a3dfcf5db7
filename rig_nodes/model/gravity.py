"""The rotor's weight and its static deflection (no ROS).

Gravity acts along −z: the rig's z axis is vertical, up (probe ``_y`` channels look
along +z, i.e. at the top of the shaft). Every model (lumped, FE) orders its DOFs as
4-DOF bodies (y, z, θy, θz), so the rigid translation of the whole rotor by +1 m in z
is the vector with a 1 at every ``.z`` label, and the weight is −g M of it (a lumped
model's disc masses, an FE model's shaft and disc masses alike).

The simulator integrates the motion about the healthy rotor's static equilibrium
under its weight, q_s = K⁻¹ F_g (the linear model's statics superpose, so the probes
show no sag). A fault whose law depends on the absolute position (a clearance, a
crack opened by the sag) evaluates it at q_s + q.
"""

from __future__ import annotations

import numpy as np

from rig_nodes.model.system import RotorSystem

STANDARD_GRAVITY = 9.80665     # m/s²
VERTICAL_AXIS = "z"            # up; gravity along −z


def vertical_translation(system: RotorSystem) -> np.ndarray:
    """q of the whole rotor lifted by 1 m (rotations zero)."""
    r = np.array([label.endswith(f".{VERTICAL_AXIS}") for label in system.dof_labels],
                 dtype=float)
    if r.sum() * 4 != system.n_dof:
        raise ValueError(f"{system.name} model: its DOF labels do not name one "
                         f".{VERTICAL_AXIS} per 4-DOF body")
    return r


def weight(system: RotorSystem, g: float = STANDARD_GRAVITY) -> np.ndarray:
    """Generalised force of the rotor's weight, N (and N·m)."""
    return -g * (system.M @ vertical_translation(system))


def static_deflection(system: RotorSystem, g: float = STANDARD_GRAVITY) -> np.ndarray:
    """q_s = K⁻¹ F_g of the healthy (linear) rotor, m and rad."""
    return np.linalg.solve(system.K, weight(system, g))
