"""Static model panels (Campbell diagram, 3-D mode shapes) and the default blueprint."""

from __future__ import annotations

import numpy as np
import pytest

from rig_nodes.model.campbell import CampbellResult
from rig_nodes.model.config import load_rotor_config
from rig_nodes.model.elements import Attachment
from rig_nodes.model.modal import RAD_S_PER_RPM, modal_analysis
from rig_nodes.model.registry import build_model
from rig_nodes.viz import entities as ent
from rig_nodes.viz.blueprint import RigLayout, default_blueprint
from rig_nodes.viz.model_scene import (
    SHAPE_SCALE,
    build_model_scene,
    campbell_geometry,
    campbell_items,
    mode_items,
    z_row,
)
from rig_nodes.viz.options import ViewOptions


@pytest.fixture(scope="module")
def system():
    return build_model("lumped", load_rotor_config(None))


@pytest.fixture(scope="module")
def scene(system):
    return build_model_scene(system, ViewOptions())


def test_excitation_lines_have_the_speed_law_slopes(scene):
    exc = scene.campbell.excitations
    np.testing.assert_allclose(exc["1xLP"][:, 1], exc["1xLP"][:, 0])           # c/min = r/min
    np.testing.assert_allclose(exc["1xHP"][:, 1], 1.5 * exc["1xHP"][:, 0])     # HP = 1.5 LP
    assert exc["1xLP"][-1, 0] == 8000.0
    assert scene.campbell.y_max == pytest.approx(1.1 * 1.5 * 8000.0)


def test_critical_speed_markers_sit_on_their_excitation_line(scene):
    crit = {label: p for label, p in scene.campbell.criticals}
    table1 = [p for label, p in crit.items() if "1xLP FW" in label]
    np.testing.assert_allclose([p[0] for p in table1][:2], [3528.0, 4524.0], atol=1.0)
    for label, (x, y) in crit.items():
        slope = 1.0 if "1xLP" in label else 1.5
        assert y == pytest.approx(slope * x, rel=1e-6), label


def test_branches_start_at_the_standstill_natural_frequencies(system, scene):
    f0 = sorted(m.frequency_hz * 60.0 for m in modal_analysis(system, 0.0, n_modes=8).modes)
    starts = sorted(pts[0, 1] for _, _, pts in scene.campbell.branches if pts[0, 0] == 0.0)
    np.testing.assert_allclose(starts, f0, rtol=1e-9)
    for _, _, pts in scene.campbell.branches:
        assert np.all(pts[:, 1] <= scene.campbell.y_max)


def test_whirl_changes_split_a_branch_into_coloured_pieces():
    """A branch that turns from backward to forward at the 11th speed (a synthetic
    result: the default model's branches keep their whirl) becomes two pieces that
    share the switching point; a branch above the frequency range is clipped."""
    lp = np.linspace(0.0, 6000.0, 31) * RAD_S_PER_RPM
    freq = np.column_stack([np.full(31, 50.0), np.linspace(100.0, 200.0, 31)])
    fwd = np.column_stack([np.where(np.arange(31) < 10, 0.1, 0.9), np.full(31, 0.9)])
    res = CampbellResult(None, lp, 1.5 * lp, freq, np.zeros((31, 2)), fwd, ["a", "b"],
                         (("LP", 1), ("HP", 1)), [])
    geo = campbell_geometry(res)
    assert geo.y_max == pytest.approx(1.1 * 1.5 * 6000.0)             # 9900 c/min
    first = [(w, p) for b, w, p in geo.branches if b == 1]
    assert [w for w, _ in first] == ["backward", "forward"]
    np.testing.assert_array_equal(first[0][1][-1], first[1][1][0])
    assert len(first[0][1]) == 11 and len(first[1][1]) == 21
    second = [p for b, _, p in geo.branches if b == 2]                # 6000..12000 c/min
    assert len(second) == 1 and second[0][-1, 1] <= 9900.0 < second[0][-1, 1] + 200.0


def test_campbell_items_are_rerun_archetypes_under_model_campbell(scene):
    import rerun as rr
    items = dict(campbell_items(scene.campbell))
    assert isinstance(items["model/campbell"], rr.Transform3D)        # y drawn upwards
    assert isinstance(items["model/campbell/branches"], rr.LineStrips2D)
    assert isinstance(items["model/campbell/critical_speeds"], rr.Points2D)
    assert set(items) >= {"model/campbell/excitation/1xLP", "model/campbell/excitation/1xHP",
                          "model/campbell/grid", "model/campbell/ticks"}


def test_z_row_is_the_y_row_turned_by_90_degrees(system):
    """Against the model's own attachment rows: row 0 is y(s), row 1 is z(s)."""
    n = system.n_dof
    for disc in system.discs.values():
        for offset in (-0.13, 0.0, 0.27):
            t = Attachment(disc.dofs, offset).transform(n)
            np.testing.assert_array_equal(z_row(t[0], system.dof_labels), t[1])


def test_z_row_refuses_a_dof_without_its_partner():
    assert z_row(np.array([1.0, 0.0]), ["N1.y", "N1.theta_y"]) is None


def test_forward_circular_modes_draw_circular_forward_orbits(system, scene):
    """Independent check of the z rows: a forward circular eigenvector has z = -i y
    at every station, so its orbits are circles of radius scale * |y|."""
    span = max(x for pts in system.stations.values() for x, _ in pts) - \
        min(x for pts in system.stations.values() for x, _ in pts)
    for geo in scene.modes:
        assert geo.mode.whirl == "forward" and geo.has_z
        if geo.mode.forward_fraction < 0.999:
            continue
        stations = [p for pts in system.stations.values() for p in pts]
        for (x, row), orbit in zip(stations, geo.orbits):
            y = row @ geo.mode.shape
            z = z_row(row, system.dof_labels) @ geo.mode.shape
            assert abs(z + 1j * y) <= 1e-6 * max(1.0, abs(y))
            r = np.hypot(orbit[:, 1], orbit[:, 2])
            np.testing.assert_allclose(r, SHAPE_SCALE * span * abs(y), rtol=1e-6, atol=1e-12)
            assert np.all(orbit[:, 0] == x)
            # turning from +y to +z: positive signed area in the (y, z) plane
            area = np.sum(orbit[:-1, 1] * orbit[1:, 2] - orbit[1:, 1] * orbit[:-1, 2])
            if abs(y) > 1e-3:
                assert area > 0


def test_deflected_lines_are_the_station_rows_times_the_shape(system, scene):
    geo = scene.modes[0]
    span = 1.0 * (max(x for pts in system.stations.values() for x, _ in pts)
                  - min(x for pts in system.stations.values() for x, _ in pts))
    for rotor, pts in system.stations.items():
        want = np.array([(row @ geo.mode.shape).real for _, row in pts]) * SHAPE_SCALE * span
        np.testing.assert_allclose(geo.lines[rotor][:, 1], want)
    items = dict(mode_items(geo))
    assert set(items) >= {"model/modes/1", "model/modes/1/LP", "model/modes/1/HP",
                          "model/modes/1/orbits", "model/modes/1/discs", "model/modes/1/info"}
    assert "57.8 Hz FW" in geo.title


def test_first_three_forward_modes_in_frequency_order(system, scene):
    forward = [m for m in modal_analysis(system, 0.0).modes if m.whirl == "forward"][:3]
    assert [g.mode.frequency_hz for g in scene.modes] == [m.frequency_hz for m in forward]
    assert [g.number for g in scene.modes] == [1, 2, 3]


def _views(container):
    for c in getattr(container, "contents", None) or []:
        if hasattr(c, "class_identifier"):
            yield c
        else:
            yield from _views(c)


def test_blueprint_has_panels_for_every_channel_and_order(system, scene):
    layout = RigLayout(tuple(c.name for c in system.probe_channels),
                       tuple(c.name for c in system.bearing_channels))
    bp = default_blueprint(layout, scene)
    tabs = bp.root_container
    names = [t.name for t in tabs.contents]
    assert names == ["Overview", "Probes", "Orbits", "Shafts & forces", "Bode 1xLP",
                     "Bode 1xHP", "Spectra", "Campbell: frequency [c/min] vs LP speed [r/min]",
                     "Mode shapes"]
    views = list(_views(tabs))
    contents = {p for v in views for p in (v.contents if isinstance(v.contents, list) else [])}
    for c in layout.probe_channels:
        assert ent.probe(c) in contents
        for order in ("1xLP", "1xHP"):
            for q in ("amplitude_pkpk", "phase_lag_deg", "polar"):
                assert ent.order(c, order, q) in contents
    for c in layout.force_channels:
        assert ent.force(c) in contents
    assert {ent.orbit(s) for s in ("D1", "D2", "D3", "D4")} <= contents
    assert {ent.shaft("lp"), ent.shaft("hp")} <= contents
    assert {ent.spectrum(s, k) for s in ("D1", "D2", "D3", "D4")
            for k in ("full", "waterfall")} <= contents
    mode_views = [v for v in views if str(v.origin).startswith("model/modes")]
    assert [str(v.origin) for v in mode_views] == ["model/modes/1", "model/modes/2",
                                                   "model/modes/3"]
    assert all("[" in v.name for v in views if v.class_identifier == "TimeSeries")
