"""Modal reduction of a rotor model for fast speed sweeps (any `RotorSystem`).

A 170-DOF FE model has a 340-state eigenproblem per speed (~0.1 s with
LAPACK on one core): a 200-speed Campbell diagram would take ~20 s. The low
modes we track live in a small subspace, so we solve in q = Φ p with Φ
made of

- the lowest non-rotating, undamped modes of each bending plane
  (the y-plane DOFs (y, θz) and the z-plane DOFs (z, θy) decouple at standstill), and
- the static deflection under a unit force at each disc in each plane (the
  unbalance load patterns), so a forced response stays exact towards zero
  frequency however few modes are kept (residual flexibility),

orthonormalised with respect to M by a Rayleigh-Ritz solve. Gyroscopic and
damping coupling between the planes and between modes are kept in the
projection (Φᵀ G Φ, Φᵀ C Φ); only modes outside the span are lost, which the
tests bound against the full solution.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sl

from rig_nodes.model.elements import DOF_PER_POINT
from rig_nodes.model.system import RotorSystem

PLANES = ("y", "z")


def plane_dofs(n_dof: int, plane: str) -> np.ndarray:
    """Indices of one bending plane: (y, θz) of every point for "y", (z, θy) for "z"."""
    if n_dof % DOF_PER_POINT:
        raise ValueError(f"n_dof = {n_dof}: must be a multiple of {DOF_PER_POINT} (y, z, θy, θz)")
    base = np.arange(0, n_dof, DOF_PER_POINT)
    first, second = (0, 3) if plane == "y" else (1, 2)
    return np.sort(np.concatenate([base + first, base + second]))


def planar_modes(system: RotorSystem, plane: str = "y", n_modes: int | None = None):
    """Undamped standstill modes of one plane: (ω rad/s ascending, shapes n_dof × n).

    Shapes are M-normalised and zero outside the plane. The problem is real
    symmetric (K, M), so close pairs and clustered modes are resolved exactly.
    """
    idx = plane_dofs(system.n_dof, plane)
    k, m = system.K[np.ix_(idx, idx)], system.M[np.ix_(idx, idx)]
    top = len(idx) if n_modes is None else min(n_modes, len(idx))
    w2, v = sl.eigh(k, m, subset_by_index=[0, top - 1])
    shapes = np.zeros((system.n_dof, top))
    shapes[idx] = v
    return np.sqrt(np.clip(w2, 0.0, None)), shapes


def static_shapes(system: RotorSystem, plane: str) -> np.ndarray:
    """Deflections of one plane under a unit force at each disc's translation DOF."""
    idx = plane_dofs(system.n_dof, plane)
    col = 0 if plane == "y" else 1
    loads = np.zeros((system.n_dof, len(system.discs)))
    for j, d in enumerate(system.discs.values()):
        loads[d.dofs[col], j] = 1.0
    out = np.zeros_like(loads)
    out[idx] = np.linalg.solve(system.K[np.ix_(idx, idx)], loads[idx])
    return out


def modal_basis(system: RotorSystem, modes_per_plane: int) -> np.ndarray:
    """M-orthonormal basis (n_dof × r): lowest modes + disc static shapes, both planes."""
    if modes_per_plane < 1:
        raise ValueError(f"modes_per_plane = {modes_per_plane}: must be >= 1")
    blocks = []
    for plane in PLANES:
        idx = plane_dofs(system.n_dof, plane)
        raw = np.hstack([planar_modes(system, plane, modes_per_plane)[1],
                         static_shapes(system, plane)])
        # Orthonormal span (a static shape may lie almost in the span of the modes:
        # drop directions below round-off), then Rayleigh-Ritz on it, so the basis
        # vectors are M-orthonormal Ritz vectors ordered by frequency.
        u, s, _ = np.linalg.svd(raw[idx] / np.linalg.norm(raw[idx], axis=0), full_matrices=False)
        q = u[:, s > 1e-10 * s[0]]
        k_r = q.T @ system.K[np.ix_(idx, idx)] @ q
        m_r = q.T @ system.M[np.ix_(idx, idx)] @ q
        _, c = sl.eigh(k_r, m_r)
        block = np.zeros((system.n_dof, q.shape[1]))
        block[idx] = q @ c
        blocks.append(block)
    return np.hstack(blocks)


def with_basis(system: RotorSystem, modes_per_plane: int) -> RotorSystem:
    """The same system, solved in a modal basis from now on (0: back to the full model)."""
    system.basis = modal_basis(system, modes_per_plane) if modes_per_plane else None
    return system
