"""Small rotors with closed-form answers, built from the production elements."""

import math

import numpy as np

from rig_nodes.model.elements import Attachment, FlexibleShaftStation, GroundSupport, RigidDisc
from rig_nodes.model.system import DiscInfo, build_system

DISC_DOFS = (0, 1, 2, 3)


def one_disc(name="J", m=10.0, jd=0.05, jp=0.08, rotor="LP"):
    at = Attachment(DISC_DOFS, 0.0)
    info = {name: DiscInfo(name, rotor, 0.0, DISC_DOFS, m, jd, jp)}
    return at, info, RigidDisc(name, rotor, at, m, jd, jp)


def jeffcott(m=10.0, EI=2.0e4, L=0.8, c=0.0, jd=0.05, jp=0.08):
    """Disc at mid-span of a massless pinned-pinned shaft on rigid supports.

    Translational stiffness 48EI/L³, tilt stiffness 12EI/L, no coupling at mid-span.
    Viscous damping c on the disc translation (a damper to ground at the disc).
    """
    at, info, disc = one_disc(m=m, jd=jd, jp=jp)
    elements = [disc, FlexibleShaftStation("shaft", at, EI, span=L, a=L / 2)]
    if c:
        elements.append(GroundSupport("damper", at, 1e-12, 1e-12, c, c))
    return build_system("jeffcott", elements, 4, info, [("J", at)])


def rigid_rotor(m=20.0, jd=0.4, jp=0.6, k1=2e6, k2=3e6, a=0.3, b=0.2):
    """Rigid rotor on two springs: k1 at distance a in front, k2 at b behind the CoM."""
    at, info, disc = one_disc(m=m, jd=jd, jp=jp)
    elements = [disc,
                GroundSupport("S1", Attachment(DISC_DOFS, -a), k1, k1),
                GroundSupport("S2", Attachment(DISC_DOFS, b), k2, k2)]
    return build_system("rigid", elements, 4, info, [("R", at)])


def rigid_rotor_frequencies(m, jd, k1, k2, a, b):
    """Zero-speed bounce/pitch frequencies (rad/s) of the coupled 2×2 problem."""
    kyy, kyt, ktt = k1 + k2, k2 * b - k1 * a, k1 * a**2 + k2 * b**2
    # det([[kyy - m w², kyt], [kyt, ktt - jd w²]]) = 0, a quadratic in w².
    A, B, C = m * jd, -(kyy * jd + ktt * m), kyy * ktt - kyt**2
    disc = math.sqrt(B * B - 4 * A * C)
    return sorted(math.sqrt((-B + s * disc) / (2 * A)) for s in (-1, 1))


def gyroscopic_pitch(jd, jp, kt, omega):
    """Forward and backward pitch frequencies (rad/s) of an uncoupled rigid rotor:
    Jd w² ∓ Jp Ω w − kθ = 0."""
    root = math.sqrt((jp * omega) ** 2 + 4 * jd * kt)
    return (jp * omega + root) / (2 * jd), (-jp * omega + root) / (2 * jd)


def nearest(values, target):
    values = np.asarray(values)
    return values[np.argmin(np.abs(values - target))]
