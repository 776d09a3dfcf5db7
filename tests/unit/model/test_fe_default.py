"""The shipped FE model (config/rotor.yaml fe:) against the lumped model it maps onto."""

from dataclasses import replace

import numpy as np
import pytest

from rig_nodes.model import RAD_S_PER_RPM, build_lumped, load_rotor_config, modal_analysis
from rig_nodes.model.elements import FlexibleShaftStation, GroundSupport
from rig_nodes.model.fe import build_fe, equivalent_bearings, fe_config_of, refined, rotor_planes
from rig_nodes.model.fe_beam import ShaftElement
from rig_nodes.model.fe_fit import fit_sections, static_mismatch
from rig_nodes.model.lumped import lumped_elements
from rig_nodes.model.lumped_vs_fe import validate
from rig_nodes.model.reduction import planar_modes
from rig_nodes.model.system import assemble
from rig_nodes.model.unbalance import default_unbalances, unbalance_response

PAPER_MODES = ["LPT bending + HP translation", "LPT bending + HP pitch",
               "fan pitch + LPT bending + HP pitch"]


@pytest.fixture(scope="module")
def cfg():
    return load_rotor_config()


@pytest.fixture(scope="module")
def fe(cfg):
    return build_fe(cfg)


@pytest.fixture(scope="module")
def report(cfg):
    return validate(cfg)


def test_mesh_has_the_papers_node_counts_and_a_node_at_every_plane(cfg, fe):
    assert 160 <= fe.n_dof <= 180
    for rotor, count in (("LP", 30), ("HP", 12)):
        xs = np.array([x for x, _ in fe.stations[rotor]])
        assert len(xs) == count and np.all(np.diff(xs) > 0)
        for name, x in rotor_planes(cfg, rotor):
            assert np.min(np.abs(xs - x)) < 1e-12, name


def test_channels_and_discs_are_the_lumped_ones(cfg, fe):
    lumped = build_lumped(cfg)
    assert [c.name for c in fe.probe_channels] == [c.name for c in lumped.probe_channels]
    assert [c.name for c in fe.bearing_channels] == [c.name for c in lumped.bearing_channels]
    assert list(fe.discs) == ["D1", "D2", "D3", "D4"]
    for name, d in fe.discs.items():
        assert (d.diametral_inertia, d.polar_inertia) == (cfg.discs[name].diametral_inertia,
                                                          cfg.discs[name].polar_inertia)


def test_each_rotor_keeps_its_lumped_total_mass(cfg, fe):
    """shaft_mass: from_discs: disc masses + shaft masses = the lumped discs, per rotor."""
    for rotor in ("LP", "HP"):
        shafts = sum(e.mass for e in fe.elements if isinstance(e, ShaftElement) and e.rotor == rotor)
        discs = sum(d.mass for d in fe.discs.values() if d.rotor == rotor)
        lumped = sum(d.mass for d in cfg.discs.values() if d.rotor == rotor)
        assert shafts > 0.5 and discs + shafts == pytest.approx(lumped, rel=1e-12)
    # and the whole mass matrix carries it: rigid translation of everything.
    ones = np.zeros(fe.n_dof)
    ones[0::4] = 1.0
    assert ones @ fe.M @ ones == pytest.approx(sum(d.mass for d in cfg.discs.values()), rel=1e-12)


def test_matrices_symmetric_definite_and_gyroscopics_skew(fe):
    for mat in (fe.M, fe.K, fe.C):
        assert np.allclose(mat, mat.T, rtol=0, atol=1e-12 * np.abs(mat).max())
    assert np.linalg.eigvalsh(fe.M).min() > 0 and np.linalg.eigvalsh(fe.K).min() > 0
    for g in fe.G.values():
        assert np.array_equal(g, -g.T) and np.abs(g).max() > 0


def test_the_papers_lpt_shaft_is_exactly_two_springs_at_its_pins(cfg):
    """Replacing the lumped model's pinned LPT shaft (Eq. 8) by springs 3EI/a³ at B2 and
    3EI/b³ at B5 on the D2 body leaves the 16x16 K unchanged: the FE mapping is exact."""
    els = lumped_elements(cfg)
    extra = equivalent_bearings(cfg)
    swapped = []
    for e in els:
        if isinstance(e, FlexibleShaftStation):
            continue
        if isinstance(e, GroundSupport) and e.name in extra:
            e = replace(e, ky=e.ky + extra[e.name], kz=e.kz + extra[e.name])
        swapped.append(e)
    k_paper, k_springs = assemble(els, 16)["K"], assemble(swapped, 16)["K"]
    assert np.abs(k_paper - k_springs).max() < 1e-9 * np.abs(k_paper).max()
    a, b = cfg.discs["D2"].x - cfg.supports["B2"].x, cfg.supports["B5"].x - cfg.discs["D2"].x
    ei = cfg.flexible_shafts["lpt_shaft"].EI
    assert extra == pytest.approx({"B2": 3 * ei / a**3, "B5": 3 * ei / b**3})


def test_coupled_first_three_modes_meet_the_acceptance(report):
    pairs = report.cases["coupled"].pairs
    assert report.accepted
    assert [p.analytical_character for p in pairs] == PAPER_MODES
    assert [p.fe_character for p in pairs] == PAPER_MODES
    for p in pairs:
        assert abs(p.relative_error) <= 0.05 and p.mac >= 0.9
        assert p.best_fe_mode == p.mode


def test_massless_shaft_variant_isolates_the_static_match(report):
    """The FE with massless shafts and the lumped disc masses differs from the lumped
    model by statics only; the fitted sections keep that below 1 % for modes 1-3."""
    v = next(v for v in report.cases["coupled"].variants if v.name == "massless shafts")
    for f, p in zip(v.frequencies_hz, report.cases["coupled"].pairs):
        assert abs(f / p.analytical_hz - 1) < 0.01


def test_missed_modes_are_explained_with_computed_numbers(report):
    missed = [p for c in report.cases.values() for p in c.pairs if not p.meets]
    for p in missed:
        assert "static stiffness at the discs is" in p.why and "Largest contribution" in p.why
    hp3 = report.cases["hp_alone"].pairs[2]       # HP shaft bending: shear of a fat tube
    assert not hp3.meets and "hp_shaft" in hp3.why


def test_doubling_the_mesh_moves_the_first_three_frequencies_less_than_half_a_percent(cfg):
    fe_cfg = replace(fe_config_of(cfg), reduction_modes=0)
    coarse = planar_modes(build_fe(cfg, fe_cfg), "y", 3)[0]
    fine_cfg = refined(fe_cfg)
    assert (fine_cfg.lp_nodes, fine_cfg.hp_nodes) == (59, 23)
    fine = planar_modes(build_fe(cfg, fine_cfg), "y", 3)[0]
    assert np.all(np.abs(fine / coarse - 1) < 0.005)


def test_fit_recovers_the_recorded_diameters_from_a_perturbed_start(cfg):
    fe_cfg = fe_config_of(cfg)
    names = ("coupling", "hp_shaft")
    start = fe_cfg
    for n in names:
        s = fe_cfg.section(n)
        bigger = replace(s.tube, outer_diameter=1.25 * s.tube.outer_diameter,
                         inner_diameter=1.25 * s.tube.inner_diameter)
        start = replace(start, sections={r: tuple(replace(x, tube=bigger) if x.name == n else x
                                                  for x in secs)
                                         for r, secs in start.sections.items()})
    result = fit_sections(cfg, start, names)
    for n in names:
        got, want = result.diameters[n], fe_cfg.section(n).tube
        assert got[0] == pytest.approx(want.outer_diameter, rel=1e-4)
        assert got[1] / got[0] == pytest.approx(want.inner_diameter / want.outer_diameter)
    assert result.after.min() == pytest.approx(fe_cfg.fit["stiffness_ratio_min"], rel=1e-4)
    assert result.after.max() == pytest.approx(fe_cfg.fit["stiffness_ratio_max"], rel=1e-4)
    lam = static_mismatch(build_fe(cfg), build_lumped(cfg))
    assert np.sum(np.log(lam) ** 2) <= np.sum(np.log(result.before) ** 2)


def test_modal_basis_reproduces_the_full_model(cfg, fe):
    full = build_fe(cfg, replace(fe_config_of(cfg), reduction_modes=0))
    assert full.basis is None and fe.basis.shape[1] < fe.n_dof / 4
    for lp_rpm in (0.0, 3000.0, 7000.0):
        w = lp_rpm * RAD_S_PER_RPM
        a = modal_analysis(full, w, 1.5 * w, n_modes=8).modes
        b = modal_analysis(fe, w, 1.5 * w, n_modes=8).modes
        for ma, mb in zip(a, b):
            assert mb.eigenvalue == pytest.approx(ma.eigenvalue, rel=1e-5)
            assert mb.whirl == ma.whirl
    lp = np.linspace(500, 8000, 40) * RAD_S_PER_RPM
    unb = default_unbalances(cfg)
    za, zb = (unbalance_response(s, unb, lp) for s in (full, fe))
    for order in ("1xLP", "1xHP"):
        pa, pb = za.probes(order), zb.probes(order)
        assert np.abs(pa - pb).max() <= 1e-4 * np.abs(pa).max()


def test_same_input_same_model(cfg, fe):
    again = build_fe(cfg)
    for name in ("M", "K", "C"):
        assert np.array_equal(getattr(fe, name), getattr(again, name))
    assert np.array_equal(fe.basis, again.basis)
