"""Static model content: the Campbell diagram (2-D) and mode shapes (3-D).

Campbell diagram, ``model/campbell/...``: x = LP speed (r/min), y = natural
frequency in cycles per minute (c/min, = r/min), so the 1xLP excitation line
is the diagonal and 1xHP has the slope of the HP/LP law; frequency in Hz is
written next to the y ticks.  Branches are drawn blue where they whirl
forward and orange where backward; critical speeds (branch meets excitation
line) are labelled points.  2-D views draw +y down; the static
`entities.FLIP_Y` on ``model/campbell`` turns it up (coordinates stay physical).

Mode shapes, ``model/modes/<k>/...`` (k = 1, 2, 3: the first forward modes
at `mode_shape_lp_rpm`): the deflected line of each rotor at one instant,
and the whirl orbit of every station over one period, x axial (m), y and z
lateral; the shape (largest translation 1) is scaled to 12 % of the rotor
span.  z displacements come from the y rows of ``system.stations`` turned by
90 deg about the axis (the model's DOFs are per node (y, z, theta_y, theta_z),
so ``z(q) = y(R q)`` with R the rotation of every node by -90 deg).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rig_nodes.model.campbell import CampbellResult, campbell
from rig_nodes.model.modal import RAD_S_PER_RPM, Mode, modal_analysis
from rig_nodes.model.system import RotorSystem
from rig_nodes.viz import entities as ent
from rig_nodes.viz.options import ViewOptions

FORWARD_COLOR = (31, 119, 180, 255)
BACKWARD_COLOR = (255, 127, 14, 255)
EXCITATION_COLORS = {"LP": (90, 90, 90, 255), "HP": (160, 40, 40, 255)}
GRID_COLOR = (200, 200, 200, 90)
SHAPE_SCALE = 0.12              # largest translation drawn as this fraction of the span
ORBIT_POINTS = 41


# -- Campbell -------------------------------------------------------------------------------

@dataclass(frozen=True)
class CampbellGeometry:
    """Campbell diagram as polylines in (LP r/min, frequency c/min)."""

    branches: list[tuple[int, str, np.ndarray]]          # (branch 1.., whirl, (n, 2) points)
    excitations: dict[str, np.ndarray]                   # "1xLP" -> (n, 2) points
    criticals: list[tuple[str, np.ndarray]]              # (label, (2,) point)
    x_max: float
    y_max: float


def campbell_geometry(result: CampbellResult) -> CampbellGeometry:
    lp = result.lp_rpm
    speed = {"LP": lp, "HP": np.abs(result.hp_rpm)}     # a line is at n |Ω| (either sense)
    excitations = {f"{n}x{s}": np.column_stack([lp, n * speed[s]])
                   for s, n in result.excitations}
    top = max(float(np.max(p[:, 1])) for p in excitations.values()) if excitations else \
        float(np.max(result.frequencies_hz)) * 60.0
    y_max = 1.1 * top
    branches = []
    fwd = result.forward_fraction >= 0.5
    for j in range(result.frequencies_hz.shape[1]):
        pts = np.column_stack([lp, result.frequencies_hz[:, j] * 60.0])
        for a, b in _runs(fwd[:, j]):
            # Include the next point so forward and backward pieces join up.
            seg = pts[a:min(b + 1, len(pts))]
            for piece in _below(seg, y_max):
                branches.append((j + 1, "forward" if fwd[a, j] else "backward", piece))
    # short labels (the speed is the x of the point, the Hz on the y ticks): long ones
    # overlapped wherever two crossings are close
    criticals = [(f"{c.lp_rpm:.0f} {c.order}x{c.excitation} "
                  f"{'FW' if c.whirl == 'forward' else 'BW'}",
                  np.array([c.lp_rpm, c.frequency_hz * 60.0]))
                 for c in result.critical_speeds if c.frequency_hz * 60.0 <= y_max]
    return CampbellGeometry(branches, excitations, criticals, float(lp[-1]), y_max)


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """[a, b) index ranges where `mask` is constant."""
    edges = np.flatnonzero(np.diff(mask.astype(np.int8))) + 1
    bounds = np.concatenate([[0], edges, [len(mask)]])
    return list(zip(bounds[:-1], bounds[1:]))


def _below(points: np.ndarray, y_max: float) -> list[np.ndarray]:
    inside = points[:, 1] <= y_max
    return [points[a:b] for a, b in _runs(inside) if inside[a] and b - a >= 2]


def nice_step(span: float, target: int = 6) -> float:
    raw = span / target
    mag = 10 ** math.floor(math.log10(raw))
    return next(m * mag for m in (1, 2, 2.5, 5, 10) if m * mag >= raw)


def campbell_items(geo: CampbellGeometry) -> list[tuple[str, object]]:
    import rerun as rr
    root = ent.CAMPBELL
    # Drawn with the frequency axis compressed to half the speed axis's length: at 1:1
    # (c/min against r/min, y_max = 1.1 x 1.5 x x_max) the diagram stood tall and narrow
    # in a landscape panel and its labels piled on each other.  Coordinates stay physical.
    squash = 0.5 * geo.x_max / geo.y_max if geo.y_max > 0 else 1.0
    flip = tuple(tuple(v * (squash if r == 1 else 1.0) for v in row)
                 for r, row in enumerate(ent.FLIP_Y))
    items: list[tuple[str, object]] = [(root, rr.Transform3D(mat3x3=flip))]
    # Grid and tick labels: 2-D views have no axes of their own.
    xs = np.arange(0.0, geo.x_max + 1e-9, nice_step(geo.x_max))
    ys = np.arange(0.0, geo.y_max + 1e-9, nice_step(geo.y_max))
    lines = [np.array([[x, 0.0], [x, geo.y_max]]) for x in xs] + \
        [np.array([[0.0, y], [geo.x_max, y]]) for y in ys]
    items.append((f"{root}/grid", rr.LineStrips2D(lines, colors=[GRID_COLOR], radii=-0.5)))
    ticks = [(x, 0.0, f"{x:.0f} r/min") for x in xs[1:]] + \
        [(0.0, y, f"{y:.0f} c/min = {y / 60:.0f} Hz") for y in ys[1:]]
    items.append((f"{root}/ticks", rr.Points2D([[x, y] for x, y, _ in ticks],
                                               labels=[t for *_, t in ticks],
                                               radii=-1.0, colors=[(120, 120, 120, 255)],
                                               show_labels=True)))
    strips, colors, labels = [], [], []
    for branch, whirl, pts in geo.branches:
        strips.append(pts)
        colors.append(FORWARD_COLOR if whirl == "forward" else BACKWARD_COLOR)
        labels.append(f"mode {branch} {'FW' if whirl == 'forward' else 'BW'}")
    items.append((f"{root}/branches", rr.LineStrips2D(strips, colors=colors, labels=labels,
                                                      radii=-1.5)))
    for name, pts in geo.excitations.items():
        items.append((f"{root}/excitation/{name}",
                      rr.LineStrips2D([pts], labels=[name], radii=-1.5,
                                      colors=[EXCITATION_COLORS[name[-2:]]])))
    if geo.criticals:
        items.append((f"{root}/critical_speeds",
                      rr.Points2D([p for _, p in geo.criticals],
                                  labels=[t for t, _ in geo.criticals], radii=-5.0,
                                  colors=[(0, 0, 0, 255)], show_labels=True)))
    return items


# -- mode shapes ------------------------------------------------------------------------------

@dataclass(frozen=True)
class ModeShapeGeometry:
    number: int                      # 1, 2, 3 as shown
    mode: Mode = field(repr=False)
    lines: dict[str, np.ndarray]     # rotor -> (n, 3) deflected line at phase 0, m
    axes: dict[str, np.ndarray]      # rotor -> (2, 3) undeformed axis
    orbits: list[np.ndarray]         # (ORBIT_POINTS, 3) per station
    discs: dict[str, np.ndarray]     # disc -> (3,) deflected centre
    has_z: bool                      # False: z rows could not be derived (drawn planar)

    @property
    def title(self) -> str:
        return (f"mode {self.number}: {self.mode.frequency_hz:.1f} Hz "
                f"{'FW' if self.mode.whirl == 'forward' else 'BW'}, {self.mode.character}")


def z_row(row: np.ndarray, dof_labels: list[str]) -> np.ndarray | None:
    """The row giving z at a station from the row giving y there (see module doc)."""
    index = {label: i for i, label in enumerate(dof_labels)}
    turn = {"y": ("z", 1.0), "z": ("y", -1.0), "theta_y": ("theta_z", 1.0),
            "theta_z": ("theta_y", -1.0)}
    out = np.zeros_like(row)
    for i in np.flatnonzero(row):
        node, _, q = dof_labels[i].rpartition(".")
        partner = turn.get(q)
        j = index.get(f"{node}.{partner[0]}") if partner else None
        if j is None:
            return None
        out[j] += partner[1] * row[i]
    return out


def mode_shape_geometry(system: RotorSystem, mode: Mode, number: int) -> ModeShapeGeometry:
    stations = system.stations
    xs_all = [x for pts in stations.values() for x, _ in pts]
    span = (max(xs_all) - min(xs_all)) if xs_all else 1.0
    scale = SHAPE_SCALE * (span or 1.0)
    theta = np.linspace(0.0, 2.0 * math.pi, ORBIT_POINTS)
    lines, axes, orbits, has_z = {}, {}, [], True
    for rotor, pts in stations.items():
        if not pts:
            continue
        x = np.array([p[0] for p in pts])
        y = np.array([p[1] @ mode.shape for p in pts])
        zr = [z_row(p[1], system.dof_labels) for p in pts]
        if any(r is None for r in zr):
            has_z, z = False, np.zeros_like(y)
        else:
            z = np.array([r @ mode.shape for r in zr])
        lines[rotor] = np.column_stack([x, scale * y.real, scale * z.real])
        axes[rotor] = np.array([[x[0], 0.0, 0.0], [x[-1], 0.0, 0.0]])
        for xi, yi, zi in zip(x, y, z):
            turn = np.exp(1j * theta)
            orbits.append(np.column_stack([np.full_like(theta, xi), scale * (yi * turn).real,
                                           scale * (zi * turn).real]))
    discs = {}
    for name, d in system.discs.items():
        yi, zi = mode.shape[d.dofs[0]], mode.shape[d.dofs[1]]
        discs[name] = np.array([d.x, scale * yi.real, scale * zi.real])
    return ModeShapeGeometry(number, mode, lines, axes, orbits, discs, has_z)


def mode_items(geo: ModeShapeGeometry) -> list[tuple[str, object]]:
    import rerun as rr
    root = ent.mode(geo.number)
    items: list[tuple[str, object]] = [(root, rr.ViewCoordinates.RIGHT_HAND_Z_UP)]
    for rotor, pts in geo.lines.items():
        items.append((f"{root}/{rotor}", rr.LineStrips3D(
            [pts], colors=[ent.ROTOR_COLORS[rotor]], radii=-2.0, labels=[f"{rotor} rotor"])))
        items.append((f"{root}/{rotor}_axis", rr.LineStrips3D(
            [geo.axes[rotor]], colors=[(150, 150, 150, 160)], radii=-0.75)))
    if geo.orbits:
        items.append((f"{root}/orbits", rr.LineStrips3D(
            geo.orbits, colors=[(100, 100, 100, 200)], radii=-0.75)))
    if geo.discs:
        items.append((f"{root}/discs", rr.Points3D(
            list(geo.discs.values()), labels=list(geo.discs), radii=-4.0,
            colors=[(0, 0, 0, 255)], show_labels=True)))
    items.append((f"{root}/info", rr.TextDocument(
        f"{geo.title}\n\nlog. decrement {geo.mode.log_decrement:.3f}, damping ratio "
        f"{geo.mode.damping_ratio:.4f}; shape scaled to {SHAPE_SCALE:.0%} of the rotor span"
        + ("" if geo.has_z else "; z not derivable from the model's stations: drawn planar"))))
    return items


# -- the whole static scene -------------------------------------------------------------------

@dataclass(frozen=True)
class ModelScene:
    campbell: CampbellGeometry
    modes: list[ModeShapeGeometry]

    def items(self) -> list[tuple[str, object]]:
        out = campbell_items(self.campbell)
        for m in self.modes:
            out += mode_items(m)
        return out


def build_model_scene(system: RotorSystem, options: ViewOptions | None = None) -> ModelScene:
    o = options or ViewOptions()
    lp = np.linspace(0.0, o.campbell_lp_max_rpm, o.campbell_speeds) * RAD_S_PER_RPM
    n_modes = min(o.campbell_modes, system.n_dof)
    result = campbell(system, lp, n_modes=n_modes)
    modal = modal_analysis(system, o.mode_shape_lp_rpm * RAD_S_PER_RPM)
    forward = [m for m in modal.modes if m.whirl == "forward"]
    chosen = (forward + [m for m in modal.modes if m.whirl != "forward"])[:o.mode_shapes]
    modes = [mode_shape_geometry(system, m, k + 1) for k, m in enumerate(chosen)]
    return ModelScene(campbell_geometry(result), modes)

