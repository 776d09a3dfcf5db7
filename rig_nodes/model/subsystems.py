"""Smaller systems cut out of a `RotorSystem` (works for the lumped and the FE model).

- `rotor_alone(system, rotor)`: one rotor with the other held fixed. The
  inter-shaft bearing B4 then ties the kept rotor to ground, which is how the
  paper's "LP rotor" and "HP rotor" FE models (Figs. 7, 8) are read here: the
  other rotor removed and B4 grounded.
- `massless_shafts(system)`: the FE stiffness statically condensed (Guyan) to
  the disc DOFs, with the discs' mass only: the FE with massless shafts, the
  lumped model's assumption.

Both keep physical DOFs, so shapes, characters and plots work unchanged.
"""

from __future__ import annotations

import numpy as np

from rig_nodes.model.elements import RigidDisc
from rig_nodes.model.system import ROTORS, DiscInfo, RotorSystem, assemble, dofs4


def rotor_dofs(system: RotorSystem, rotor: str) -> list[int]:
    """DOFs moved by the elements that spin with `rotor` (its discs and shafts)."""
    cols = set()
    for el in system.elements:
        if getattr(el, "rotor", None) == rotor:
            cols.update(np.nonzero(np.abs(el.transform(system.n_dof)).sum(axis=0))[0].tolist())
    return sorted(cols)


def static_transform(k: np.ndarray, masters: list[int],
                     free: list[int] | None = None) -> np.ndarray:
    """Guyan transformation T (n × m): q = T q_m, the other `free` DOFs in static
    equilibrium, DOFs outside `free` held at zero (default: all DOFs free)."""
    n = k.shape[0]
    free = list(range(n)) if free is None else list(free)
    master_set = set(masters)
    slaves = [i for i in free if i not in master_set]
    t = np.zeros((n, len(masters)))
    t[masters, np.arange(len(masters))] = 1.0
    if slaves:
        t[slaves] = -np.linalg.solve(k[np.ix_(slaves, slaves)], k[np.ix_(slaves, masters)])
    return t


def condensed_stiffness(system: RotorSystem, masters: list[int]) -> np.ndarray:
    """Static stiffness at `masters`: K_mm − K_ms K_ss⁻¹ K_sm."""
    t = static_transform(system.K, masters)
    return t.T @ system.K @ t


def transformed(system: RotorSystem, t: np.ndarray, masters: list[int], name: str,
                mass: np.ndarray | None = None,
                gyro: dict[str, np.ndarray] | None = None) -> RotorSystem:
    """The system in coordinates q_m with q = T q_m (M, G replaceable, e.g. discs only)."""
    pos = {d: j for j, d in enumerate(masters)}
    discs = {n: DiscInfo(d.name, d.rotor, d.x, dofs4(pos[i] for i in d.dofs), d.mass,
                         d.diametral_inertia, d.polar_inertia)
             for n, d in system.discs.items() if all(i in pos for i in d.dofs)}
    keep = [j for j, c in enumerate(system.probe_channels)
            if np.abs(system.probe_matrix[j] @ t).any()]
    m = system.M if mass is None else mass
    g = system.G if gyro is None else gyro
    stations = {r: [(x, row @ t) for x, row in pts] for r, pts in system.stations.items()
                if any(np.abs(row @ t).any() for _, row in pts)}
    return RotorSystem(
        name=name, dof_labels=[system.dof_labels[i] for i in masters],
        M=t.T @ m @ t, K=t.T @ system.K @ t, C=t.T @ system.C @ t,
        G={r: t.T @ g[r] @ t for r in ROTORS}, speed_ratio=system.speed_ratio, discs=discs,
        probe_channels=[system.probe_channels[j] for j in keep],
        probe_matrix=system.probe_matrix[keep] @ t,
        bearing_channels=list(system.bearing_channels),
        bearing_stiffness_map=system.bearing_stiffness_map @ t,
        bearing_damping_map=system.bearing_damping_map @ t, stations=stations,
        elements=[])


def rotor_alone(system: RotorSystem, rotor: str) -> RotorSystem:
    """`rotor` with the other rotor held fixed (B4 grounded on the kept side)."""
    keep = rotor_dofs(system, rotor)
    t = np.zeros((system.n_dof, len(keep)))
    t[keep, np.arange(len(keep))] = 1.0
    return transformed(system, t, keep, f"{system.name} {rotor} rotor alone")


def massless_shafts(system: RotorSystem, rotor: str | None = None,
                    fixed=()) -> RotorSystem:
    """Guyan condensation to the disc DOFs with the mass and gyroscopics of the discs
    only (of one rotor, the other held fixed, if `rotor` is given; `fixed` DOFs are
    held at zero too, e.g. pinned ends)."""
    free = list(range(system.n_dof)) if rotor is None else rotor_dofs(system, rotor)
    free = [i for i in free if i not in set(fixed)]
    discs = [d for d in system.discs.values() if rotor is None or d.rotor == rotor]
    masters = [i for d in discs for i in d.dofs]
    own = assemble([e for e in system.elements if isinstance(e, RigidDisc)], system.n_dof)
    label = "massless shafts" if rotor is None else f"{rotor} rotor alone, massless shafts"
    return transformed(system, static_transform(system.K, masters, free), masters,
                       f"{system.name} ({label})", mass=own["M"], gyro=own["G"])
