"""Physical points of a rotor model, found by name (no DOF index is written anywhere).

A fault acts on coordinates of named points; each name resolves, for the
lumped and the FE model alike, to the rows that give the point's
(y, z, θy, θz) from the DOF vector q (`Attachment.transform`):

  ``D1`` .. (discs)       the disc centre (`RotorSystem.discs`)
  ``B1`` .. (supports)    the support's attachment point on the rotor (GroundSupport)
  ``B4.lp``, ``B4.hp``    the two rings of an inter-shaft bearing (InterShaftBearing)
  ``C1``, ``C2``          the coupling's ends: the lumped model's ``coupling`` beam, or
                          the first and last node of the FE shaft elements of the
                          ``coupling`` section
  ``probe:D1`` ..         a probe plane (y and z rows only: from the probe matrix)

Forces in these coordinates act on q through the transposed rows (virtual
work: f_q = Rᵀ f_local), so a point found here is where the force acts.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from rig_nodes.errors import ConfigError
from rig_nodes.model.elements import BeamConnector, GroundSupport, InterShaftBearing
from rig_nodes.model.system import RotorSystem

COUPLING = "coupling"


def _coupling_ends(system: RotorSystem) -> tuple[np.ndarray, np.ndarray] | None:
    n = system.n_dof
    for el in system.elements:
        if isinstance(el, BeamConnector) and el.name == COUPLING:
            return el.end1.transform(n), el.end2.transform(n)
    chain: list[Any] = [el for el in system.elements if getattr(el, "node1", None) is not None
                        and f".{COUPLING}." in getattr(el, "name", "")]
    if chain:
        first, last = chain[0], chain[-1]
        rows = []
        for node in (first.node1, last.node2):
            t = np.zeros((4, n))
            t[np.arange(4), list(node)] = 1.0
            rows.append(t)
        return rows[0], rows[1]
    return None


def point_names(system: RotorSystem) -> list[str]:
    names = list(system.discs)
    for el in system.elements:
        if isinstance(el, GroundSupport):
            names.append(el.name)
        elif isinstance(el, InterShaftBearing):
            names += [f"{el.name}.lp", f"{el.name}.hp"]
    if _coupling_ends(system) is not None:
        names += ["C1", "C2"]
    names += [f"probe:{ch.name[:-2]}" for ch in system.probe_channels[::2]]
    return names


def point_rows(system: RotorSystem, name: str, where: str = "point") -> np.ndarray:
    """(4, n_dof) rows of (y, z, θy, θz) of the named point; (2, n_dof) for a probe plane."""
    n = system.n_dof
    if name in system.discs:
        t = np.zeros((4, n))
        t[np.arange(4), list(system.discs[name].dofs)] = 1.0
        return t
    for el in system.elements:
        if isinstance(el, GroundSupport) and el.name == name:
            return el.at.transform(n)
        if isinstance(el, InterShaftBearing) and name in (f"{el.name}.lp", f"{el.name}.hp"):
            return (el.lp if name.endswith(".lp") else el.hp).transform(n)
    if name in ("C1", "C2"):
        ends = _coupling_ends(system)
        if ends is not None:
            return ends[0] if name == "C1" else ends[1]
    if name.startswith("probe:"):
        station = name[len("probe:"):]
        names = [ch.name for ch in system.probe_channels]
        if f"{station}_x" in names:
            i = names.index(f"{station}_x")
            return system.probe_matrix[i:i + 2].copy()
    raise ConfigError(f"{where} = {name!r}: no such point on the {system.name} model; "
                      f"allowed: {', '.join(point_names(system))}")


def radial_rows(system: RotorSystem, name: str, where: str = "point") -> np.ndarray:
    """(2, n_dof): the point's y and z."""
    return point_rows(system, name, where)[:2]


def static_stiffness(system: RotorSystem, rows: np.ndarray) -> np.ndarray:
    """Stiffness the rest of the rotor offers at these coordinates: (R K⁻¹ Rᵀ)⁻¹."""
    return np.linalg.inv(rows @ np.linalg.solve(system.K, rows.T))


def coupling_length(system: RotorSystem) -> float:
    """Length of the coupling between C1 and C2, m."""
    for el in system.elements:
        if isinstance(el, BeamConnector) and el.name == COUPLING:
            return float(el.length)
    chain: list[Any] = [el for el in system.elements if getattr(el, "node1", None) is not None
                        and f".{COUPLING}." in getattr(el, "name", "")]
    if not chain:
        raise ConfigError(f"the {system.name} model has no coupling (no element named "
                          f"{COUPLING!r})")
    return float(sum(el.length for el in chain))


def effective_mass(system: RotorSystem, rows: np.ndarray) -> float:
    """Mass a force at these coordinates sees first: 1 / (R M⁻¹ Rᵀ)_00, kg."""
    return float(1.0 / (rows[:1] @ np.linalg.solve(system.M, rows[:1].T))[0, 0])
