"""`RotorSystem`: assembled matrices of a dual rotor plus what the rig measures on it.

Both the lumped 16-DOF model and the FE model produce a `RotorSystem`; every
analysis (modal, Campbell, unbalance, simulation) takes one, so the two models
share one code path for results, plots and output.

Equation of motion:
    M q̈ + (C + Ω_LP G_LP + Ω_HP G_HP) q̇ + K q = f(t)
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rig_nodes.model.elements import Attachment, Element

ROTORS = ("LP", "HP")
DIRECTIONS = ("y", "z", "theta_y", "theta_z")
RAD_S_PER_RPM_ = 2 * np.pi / 60


@dataclass(frozen=True)
class HpSpeedLaw:
    """HP speed as a function of LP: ``ratio`` x LP, or the table HP(LP) (r/min, linear
    between points) when given. A negative HP speed is a counter-rotating HP spool: it
    spins about −x while LP spins about +x (docs/conventions.md)."""
    ratio: float
    lp_rpm: tuple[float, ...] | None = None
    hp_rpm: tuple[float, ...] | None = None

    @property
    def direction(self) -> int:
        """+1 co-rotating, −1 counter-rotating."""
        return 1 if self.ratio > 0 else -1

    def __call__(self, omega_lp):
        lp = np.asarray(omega_lp, dtype=float)
        if self.lp_rpm is None:
            return self.ratio * lp
        top = self.lp_rpm[-1] * RAD_S_PER_RPM_
        if np.any(lp > top * (1 + 1e-9)):
            from rig_nodes.errors import RigError
            raise RigError(f"LP {float(np.max(lp)) / RAD_S_PER_RPM_:.0f} r/min: beyond the "
                           f"hp_speed_table (LP {self.lp_rpm[0]:g}..{self.lp_rpm[-1]:g} r/min); "
                           f"extend the table or sweep less far")
        return np.interp(lp, np.asarray(self.lp_rpm) * RAD_S_PER_RPM_,
                         np.asarray(self.hp_rpm) * RAD_S_PER_RPM_)

    def describe(self) -> str:
        if self.lp_rpm is None:
            sense = "co-rotating" if self.ratio > 0 else "counter-rotating"
            return f"HP = {self.ratio:g} x LP ({sense})"
        return f"HP = table(LP), {len(self.lp_rpm)} points"


@dataclass(frozen=True)
class Channel:
    name: str
    unit: str        # SI unit of the channel ("m" for probes, "N" for forces)
    rotor: str = ""  # for probes: the rotor whose surface the probe sees ("LP"/"HP")


@dataclass
class RotorSystem:
    name: str
    dof_labels: list[str]
    M: np.ndarray
    K: np.ndarray
    C: np.ndarray
    G: dict[str, np.ndarray]              # per rotor, per unit spin speed (rad/s)
    speed_ratio: float                    # default HP/LP ratio (< 0: counter-rotating)
    discs: dict[str, DiscInfo]
    probe_channels: list[Channel]
    probe_matrix: np.ndarray              # (n_probe_channels, n_dof): displacement, m
    bearing_channels: list[Channel]
    bearing_stiffness_map: np.ndarray     # (n_bearing_channels, n_dof): force = Kb q + Cb q̇
    bearing_damping_map: np.ndarray
    # Points for drawing mode shapes: per rotor, (x, row) with y(x) = row @ q.
    stations: dict[str, list[tuple[float, np.ndarray]]] = field(default_factory=dict)
    elements: list[Element] = field(default_factory=list, repr=False)
    # Optional reduction basis (n_dof × r, real, M-orthonormal): eigen-solutions and
    # forced responses are then solved for q = basis @ p and mapped back to q, so
    # every consumer still sees physical DOFs (rig_nodes/model/reduction.py).
    basis: np.ndarray | None = field(default=None, repr=False)
    # HP(LP) of the description (None: speed_ratio x LP).
    hp_law: HpSpeedLaw | None = field(default=None, repr=False)

    @property
    def n_dof(self) -> int:
        return self.M.shape[0]

    def gyroscopic(self, omega_lp: float, omega_hp: float) -> np.ndarray:
        return omega_lp * self.G["LP"] + omega_hp * self.G["HP"]

    def solver_matrices(self) -> RotorSystem | Projection:
        """What the solvers work on: the system itself, or its projection on `basis`."""
        if self.basis is None:
            return self
        cached = getattr(self, "_projection", None)
        if cached is None or cached.basis is not self.basis:
            cached = Projection.of(self)
            object.__setattr__(self, "_projection", cached)
        return cached

    def hp_speed(self, omega_lp, ratio: float | None = None):
        """HP speed (rad/s, signed) at LP speed(s): `ratio` x LP if given, else the law."""
        if ratio is None and self.hp_law is not None:
            return self.hp_law(omega_lp)
        return (self.speed_ratio if ratio is None else ratio) * np.asarray(omega_lp)

    # ---- lookups by name (faults, sensors and reports find parts of the model by name)

    def element(self, name: str) -> Element:
        """The element (disc, support, bearing, connector, shaft) of that name."""
        for el in self.elements:
            if getattr(el, "name", None) == name:
                return el
        names = [getattr(e, "name", "") for e in self.elements]
        raise KeyError(f"{name!r}: no element of the {self.name} model has this name; "
                       f"there are {', '.join(n for n in names if '.' not in n)}")

    def body_dofs(self, name: str, direction: str | None = None) -> tuple[int, ...]:
        """Global DOF indices (y, z, θy, θz) of a named disc's body, or of one direction."""
        if name not in self.discs:
            raise KeyError(f"{name!r}: not a disc of the {self.name} model "
                           f"({', '.join(self.discs)})")
        dofs = self.discs[name].dofs
        if direction is None:
            return dofs
        if direction not in DIRECTIONS:
            raise KeyError(f"direction {direction!r}: allowed {', '.join(DIRECTIONS)}")
        return (dofs[DIRECTIONS.index(direction)],)

    def point_map(self, name: str) -> np.ndarray:
        """(rows, n_dof) map q -> the local coordinates of a named element: (y, z, θy, θz)
        of a disc's centre, (y, z) of a support's point, LP − HP of an inter-shaft
        bearing, both ends of a connector."""
        return self.element(name).transform(self.n_dof)

    def disc_dofs(self) -> list[int]:
        return [i for d in self.discs.values() for i in d.dofs]

    def unbalance_vector(self, disc: str) -> np.ndarray:
        """Complex force pattern per unit (U Ω² e^{iβ}) of an unbalance on a disc.

        F_y = Re(U Ω² e^{iβ} e^{iΨ}), F_z = Re(−i U Ω² e^{iβ} e^{iΨ}): the heavy spot
        turns with the shaft from +y towards +z (docs/conventions.md).
        """
        b = np.zeros(self.n_dof, dtype=complex)
        y, z = self.discs[disc].dofs[:2]
        b[y], b[z] = 1.0, -1j
        return b


@dataclass
class Projection:
    """M, K, C, G of a system in the coordinates p of q = basis @ p."""
    basis: np.ndarray
    M: np.ndarray
    K: np.ndarray
    C: np.ndarray
    G: dict[str, np.ndarray]

    @classmethod
    def of(cls, system: RotorSystem) -> Projection:
        b = system.basis
        assert b is not None, "a projection needs the system's basis"
        return cls(basis=b, M=b.T @ system.M @ b, K=b.T @ system.K @ b, C=b.T @ system.C @ b,
                   G={r: b.T @ g @ b for r, g in system.G.items()})


@dataclass(frozen=True)
class DiscInfo:
    name: str
    rotor: str
    x: float
    dofs: tuple[int, int, int, int]
    mass: float
    diametral_inertia: float
    polar_inertia: float


def build_system(name: str, elements: Sequence[Element], n_dof: int, discs: dict[str, DiscInfo],
                 probes: list[tuple], speed_ratio: float = 1.0,
                 dof_labels: list[str] | None = None,
                 stations: dict | None = None,
                 hp_law: HpSpeedLaw | None = None) -> RotorSystem:
    """Assemble a RotorSystem from elements; probes are (station name, point[, rotor]).

    Bearing-force channels are made for every GroundSupport and
    InterShaftBearing, sorted by name (B1_y, B1_z, B2_y, ...).
    """
    from rig_nodes.model.elements import FlexibleShaftStation, GroundSupport, InterShaftBearing
    mats = assemble(elements, n_dof)
    probe_channels, rows = [], []
    for station, at, *rest in probes:
        rows.append(probe_rows(at, n_dof))
        rotor = rest[0] if rest else ""
        probe_channels += [Channel(f"{station}_x", "m", rotor),
                           Channel(f"{station}_y", "m", rotor)]
    bearings: list[Element] = sorted(
        (e for e in elements if isinstance(e, (GroundSupport, InterShaftBearing))),
        key=lambda e: e.name)
    shafts = [e for e in elements if isinstance(e, FlexibleShaftStation)]
    b_channels, b_k, b_c = bearing_rows(bearings, n_dof, shafts)
    return RotorSystem(
        name=name, dof_labels=dof_labels or [f"q{i}" for i in range(n_dof)],
        M=mats["M"], K=mats["K"], C=mats["C"], G=mats["G"], speed_ratio=speed_ratio,
        discs=discs, probe_channels=probe_channels,
        probe_matrix=np.vstack(rows) if rows else np.zeros((0, n_dof)),
        bearing_channels=b_channels,
        bearing_stiffness_map=b_k if len(b_k) else np.zeros((0, n_dof)),
        bearing_damping_map=b_c if len(b_c) else np.zeros((0, n_dof)),
        stations=stations or {}, elements=list(elements), hp_law=hp_law)


def dofs4(dofs: Iterable[int]) -> tuple[int, int, int, int]:
    """The four DOF indices (y, z, theta_y, theta_z) of a node or disc."""
    a, b, c, d = dofs
    return (a, b, c, d)


def assemble(elements: Sequence[Element], n_dof: int) -> dict[str, Any]:
    """Sum Tᵀ k T over elements; gyroscopic matrices are kept per rotor ("G": rotor ->
    matrix; "M", "K", "C": matrices)."""
    out: dict[str, Any] = {"M": np.zeros((n_dof, n_dof)), "K": np.zeros((n_dof, n_dof)),
                           "C": np.zeros((n_dof, n_dof)),
                           "G": {r: np.zeros((n_dof, n_dof)) for r in ROTORS}}
    for el in elements:
        t = el.transform(n_dof)
        for key, local in (("M", el.local_mass()), ("K", el.local_stiffness()),
                           ("C", el.local_damping())):
            if local is not None:
                out[key] += t.T @ local @ t
        gyro = el.local_gyroscopic()
        if gyro is not None:
            rotor, g = gyro
            out["G"][rotor] += t.T @ g @ t
    return out


def probe_rows(at: Attachment, n_dof: int) -> np.ndarray:
    """Two rows: probe x along +y, probe y along +z at the attachment point."""
    return at.transform(n_dof)[:2]


def bearing_rows(elements: Sequence[Element], n_dof: int, shafts: Sequence[Any] = ()
                 ) -> tuple[list[Channel], np.ndarray, np.ndarray]:
    """Force channels (y, z) of each support: force the rotor puts on the support.

    A support at the end of a pinned flexible shaft also carries the shaft's
    end reaction. For B4 the channel is the force the LP rotor exerts on the HP
    rotor (k (q_LP − q_HP) at the bearing plane), i.e. the force between the rotors.
    """
    reactions: dict[str, Any] = {}
    for shaft in shafts:
        start, end = shaft.end_reactions(n_dof)
        for name, rows in ((shaft.start_support, start), (shaft.end_support, end)):
            if name:
                reactions[name] = reactions.get(name, 0) + rows
    channels, kmap, cmap = [], [], []
    for el in elements:
        kl, cl = el.local_stiffness(), el.local_damping()
        assert kl is not None and cl is not None, f"{el.name}: a bearing has k and c"
        t = el.transform(n_dof)[:2]
        extra = reactions.get(el.name, np.zeros((2, n_dof)))
        for row, axis in enumerate("yz"):
            channels.append(Channel(f"{el.name}_{axis}", "N"))
            kmap.append(kl[row, row] * t[row] + extra[row])
            cmap.append(cl[row, row] * t[row])
    return channels, np.array(kmap), np.array(cmap)
