"""Rotor elements that own their matrices.

Each element works in its own local coordinates and carries a transformation
``T`` (local × global DOF) from the global DOF vector. The assembler adds
``Tᵀ k T``; because every element's local matrix is symmetric (stiffness,
damping, mass) or skew-symmetric (gyroscopic), the global ones are too, by
construction.

Kinematics (docs/conventions.md): a body point at axial offset ``s`` from its
reference (a disc centre or an FE node) moves ``y + s θz``, ``z − s θy`` and
keeps the body's tilts. In the y-plane the slope is ``θz``, in the z-plane it is
``−θy``; planar beam formulas are written once in ``(w, φ)`` and mapped to both
planes with `PLANE_Y` / `PLANE_Z`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

DOF_PER_POINT = 4  # (y, z, θy, θz)
# Rows pick (w, φ) of one point in a plane from (y, z, θy, θz).
PLANE_Y = np.array([[1.0, 0, 0, 0], [0, 0, 0, 1.0]])
PLANE_Z = np.array([[0, 1.0, 0, 0], [0, 0, -1.0, 0]])


def rigid_offset(s: float) -> np.ndarray:
    """(4×4) map from a body reference's (y, z, θy, θz) to a point at offset s."""
    return np.array([[1.0, 0, 0, s],
                     [0, 1.0, -s, 0],
                     [0, 0, 1.0, 0],
                     [0, 0, 0, 1.0]])


def planar_to_local(k_planar: np.ndarray, n_points: int) -> np.ndarray:
    """Same planar matrix in both planes: (2n×2n) in (w, φ) per point -> (4n×4n)."""
    out = np.zeros((4 * n_points, 4 * n_points))
    for plane in (PLANE_Y, PLANE_Z):
        s = np.zeros((2 * n_points, 4 * n_points))
        for p in range(n_points):
            s[2 * p:2 * p + 2, 4 * p:4 * p + 4] = plane
        out += s.T @ k_planar @ s
    return out


@dataclass(frozen=True)
class Attachment:
    """A point rigidly attached to a 4-DOF body (disc or FE node) at an axial offset."""
    dofs: tuple[int, int, int, int]   # global indices of the body's (y, z, θy, θz)
    offset: float = 0.0               # m

    def transform(self, n_dof: int) -> np.ndarray:
        t = np.zeros((DOF_PER_POINT, n_dof))
        t[:, list(self.dofs)] = rigid_offset(self.offset)
        return t


class Element:
    """Base: no local matrices; subclasses override what they have."""

    name: str                  # every element is named (a dataclass field of each subclass)

    def transform(self, n_dof: int) -> np.ndarray:
        raise NotImplementedError

    def local_mass(self) -> np.ndarray | None:
        return None

    def local_stiffness(self) -> np.ndarray | None:
        return None

    def local_damping(self) -> np.ndarray | None:
        return None

    def local_gyroscopic(self) -> tuple[str, np.ndarray] | None:
        """(rotor name, G per unit spin speed), G skew-symmetric."""
        return None


@dataclass(frozen=True)
class RigidDisc(Element):
    """Paper Eqs. 2-3: translation mass, diametral inertia, gyroscopic coupling Jp·Ω."""
    name: str
    rotor: str                 # "LP" or "HP": the shaft whose speed spins it
    at: Attachment
    mass: float
    diametral_inertia: float
    polar_inertia: float

    def transform(self, n_dof):
        return self.at.transform(n_dof)

    def local_mass(self):
        m, jd = self.mass, self.diametral_inertia
        return np.diag([m, m, jd, jd])

    def local_gyroscopic(self):
        # T_r ∋ Jp Ω θ̇y θz  ->  Jd θ̈y + Jp Ω θ̇z = 0,  Jd θ̈z − Jp Ω θ̇y = 0.
        g = np.zeros((4, 4))
        g[2, 3] = self.polar_inertia
        g[3, 2] = -self.polar_inertia
        return self.rotor, g


@dataclass(frozen=True)
class GroundSupport(Element):
    """Elastic support to ground (Eq. 5): springs/dampers in y and z at a point."""
    name: str
    at: Attachment
    ky: float
    kz: float
    cy: float = 0.0
    cz: float = 0.0

    def transform(self, n_dof):
        return self.at.transform(n_dof)[:2]

    def local_stiffness(self):
        return np.diag([self.ky, self.kz])

    def local_damping(self):
        return np.diag([self.cy, self.cz])


@dataclass(frozen=True)
class InterShaftBearing(Element):
    """Inter-shaft bearing (Eq. 6): springs on the LP−HP relative motion at one plane.

    Translational stiffness in y, z and an angular stiffness k_theta on the
    relative tilts (a roller bearing resists misalignment a little).
    Local coordinates: (Δy, Δz, Δθy, Δθz) = LP point − HP point.
    """
    name: str
    lp: Attachment
    hp: Attachment
    ky: float
    kz: float
    k_theta: float
    cy: float = 0.0
    cz: float = 0.0

    def transform(self, n_dof):
        return self.lp.transform(n_dof) - self.hp.transform(n_dof)

    def local_stiffness(self):
        return np.diag([self.ky, self.kz, self.k_theta, self.k_theta])

    def local_damping(self):
        return np.diag([self.cy, self.cz, 0.0, 0.0])


def euler_bernoulli_stiffness(EI: float, length: float) -> np.ndarray:
    """Planar (w1, φ1, w2, φ2) stiffness of a uniform Euler-Bernoulli beam."""
    L = length
    return EI / L**3 * np.array([[12, 6 * L, -12, 6 * L],
                                 [6 * L, 4 * L**2, -6 * L, 2 * L**2],
                                 [-12, -6 * L, 12, -6 * L],
                                 [6 * L, 2 * L**2, -6 * L, 4 * L**2]])


@dataclass(frozen=True)
class BeamConnector(Element):
    """Massless Euler-Bernoulli beam between two attachment points (Eq. 7 coupling, HP shaft).

    The paper's coupling is a short shaft of bending stiffness E_c I_c and
    length L_c between C1 (on the D1 body) and C2 (on the D2 body); the HP
    shaft is the same element between the D3 and D4 centres.
    """
    name: str
    end1: Attachment
    end2: Attachment
    EI: float
    length: float

    def transform(self, n_dof):
        return np.vstack([self.end1.transform(n_dof), self.end2.transform(n_dof)])

    def local_stiffness(self):
        return planar_to_local(euler_bernoulli_stiffness(self.EI, self.length), 2)


def simply_supported_flexibility(EI: float, span: float, a: float) -> np.ndarray:
    """Planar flexibility (w, φ per unit force, moment) of a pinned-pinned beam at x = a.

    Classic results for a load at distance a from one support (b = L − a):
    w/F = a²b²/(3EIL), φ/F = w/M = ab(b − a)/(3EIL), φ/M = (3a² − 3aL + L²)/(3EIL).
    """
    L, b = span, span - a
    return np.array([[a**2 * b**2, a * b * (b - a)],
                     [a * b * (b - a), 3 * a**2 - 3 * a * L + L**2]]) / (3 * EI * L)


@dataclass(frozen=True)
class FlexibleShaftStation(Element):
    """The paper's flexible LPT shaft (Eq. 8) acting on the disc it carries.

    The shaft is pinned at the bearing planes B2 and B5 (span L_l) and the disc
    sits at a distance a from B2. Its strain energy is ½ Fᵀ δ F with the
    flexibility δ of Eq. 8; expressed in the disc's displacements this is
    ½ qᵀ δ⁻¹ q. As in the paper (Eq. 9 has only D2 terms), the shaft chord is the
    bearing line, so the element ties the disc to ground in parallel with the
    supports that act on the same body.
    """
    name: str
    at: Attachment
    EI: float
    span: float
    a: float
    start_support: str = ""      # support at the shaft's start plane (B2)
    end_support: str = ""        # support at its end plane (B5)

    def transform(self, n_dof):
        return self.at.transform(n_dof)

    def end_reactions(self, n_dof: int) -> tuple[np.ndarray, np.ndarray]:
        """(2×n_dof) maps q -> force (y, z) the shaft puts on its start and end supports.

        Rigid-body equilibrium of the pinned shaft under the disc's load (P, M)
        at a: R_start = (P b − M)/L, R_end = (P a + M)/L, in each plane.
        """
        k_planar = np.linalg.inv(simply_supported_flexibility(self.EI, self.span, self.a))
        t = self.transform(n_dof)
        b = self.span - self.a
        start, end = np.zeros((2, n_dof)), np.zeros((2, n_dof))
        for row, plane in enumerate((PLANE_Y, PLANE_Z)):
            load = k_planar @ plane @ t          # (P, M) of this plane
            start[row] = (b * load[0] - load[1]) / self.span
            end[row] = (self.a * load[0] + load[1]) / self.span
        return start, end

    def flexibility(self) -> np.ndarray:
        """4×4 δ in (Fy, Fz, My, Mz) -> (y, z, θy, θz): the structure of Eq. 8."""
        d = simply_supported_flexibility(self.EI, self.span, self.a)
        delta = np.zeros((4, 4))
        # y-plane: (y, θz) from (Fy, Mz). z-plane: (z, −θy) from (Fz, −My).
        delta[np.ix_([0, 3], [0, 3])] = d
        delta[np.ix_([1, 2], [1, 2])] = np.array([[d[0, 0], -d[0, 1]], [-d[1, 0], d[1, 1]]])
        return delta

    def local_stiffness(self):
        return np.linalg.inv(self.flexibility())
