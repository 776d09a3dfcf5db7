"""The FE path (ShaftElement -> build_system -> eigen-solvers) against closed forms."""

import math

import numpy as np
import pytest

from rig_nodes.model.fe_beam import TubeSection
from rig_nodes.model.modal import modal_analysis
from rig_nodes.model.subsystems import condensed_stiffness, massless_shafts
from rig_nodes.model.system import build_system

from fe_rotors import (
    STEEL,
    cantilever,
    constrained,
    frequencies,
    jeffcott_fe,
    node,
    pinned_on_stiff_springs,
    pinned_pinned,
    solid,
    timoshenko_pinned_frequency,
    uniform_shaft,
)


def test_pinned_pinned_euler_bernoulli_frequencies():
    """ω_n = (nπ/L)² √(EI/ρA) for a slender shaft (shear and rotary inertia off)."""
    L, s = 1.2, solid(0.03)
    w = frequencies(pinned_pinned(L, s, 24, shear=False, rotary_inertia=False), 3)
    for n in (1, 2, 3):
        exact = (n * math.pi / L) ** 2 * math.sqrt(s.EI / (STEEL.density * s.area))
        assert w[n - 1] == pytest.approx(exact, rel=2e-5)


def test_pinned_pinned_thick_shaft_matches_the_exact_timoshenko_equation():
    """L/D = 4: shear and rotary inertia lower mode 3 by a fifth; the FE converges to the
    exact Timoshenko frequency equation, not to Euler-Bernoulli.

    With shear the element's consistent mass converges as h² (Φ = 12EI/(κGAh²) grows
    as the mesh is refined), so the two finest meshes are Richardson-extrapolated."""
    L, s = 0.4, TubeSection(0.1, 0.05, STEEL)
    w40, w80 = (frequencies(pinned_pinned(L, s, n), 3) for n in (40, 80))
    extrapolated = (4 * w80 - w40) / 3
    for n in (1, 2, 3):
        exact = timoshenko_pinned_frequency(n, L, s)
        eb = (n * math.pi / L) ** 2 * math.sqrt(s.EI / (STEEL.density * s.area))
        assert w80[n - 1] == pytest.approx(exact, rel=5e-4)
        assert extrapolated[n - 1] == pytest.approx(exact, rel=2e-6)
        assert abs(w40[n - 1] - exact) > 3.5 * abs(w80[n - 1] - exact)   # h² convergence
        assert exact < eb * (1 - 0.05 * n)           # the test can tell the two apart


def test_cantilever_frequencies():
    """β_n L = 1.8751, 4.6941, 7.8548: ω_n = (β_n L)² √(EI/(ρA L⁴))."""
    L, s = 0.9, solid(0.02)
    w = frequencies(cantilever(L, s, 30, shear=False, rotary_inertia=False), 3)
    scale = math.sqrt(s.EI / (STEEL.density * s.area * L**4))
    for got, beta_l in zip(w, (1.875104069, 4.694091133, 7.854757438)):
        assert got == pytest.approx(beta_l**2 * scale, rel=2e-5)


@pytest.mark.parametrize("shear", [False, True])
def test_disc_on_a_massless_fe_shaft_is_a_jeffcott_rotor(shear):
    """The FE shaft condensed to the disc (massless shafts, as the validation's variant):
    translation √(k/m) with k = 1/(L³/48EI + L/(4κGA)) (a central load on a simply
    supported Timoshenko beam); tilt √(12EI/(L Jd)) for Euler-Bernoulli."""
    L, d, m, jd, jp = 0.3, 0.05, 8.0, 0.03, 0.05
    s = solid(d)
    shaft, pins = jeffcott_fe(L, s, 12, m, jd, jp, shear=shear)
    system = massless_shafts(shaft, fixed=pins)
    assert system.n_dof == 4
    w = frequencies(system, 2)
    kga = s.shear_coefficient * STEEL.G * s.area
    k = 1 / (L**3 / (48 * s.EI) + (L / (4 * kga) if shear else 0.0))
    assert w[0] == pytest.approx(math.sqrt(k / m), rel=1e-9)
    if not shear:
        assert w[1] == pytest.approx(math.sqrt(12 * s.EI / (L * jd)), rel=1e-9)
    else:
        assert w[1] < math.sqrt(12 * s.EI / (L * jd))      # shear softens the tilt too


def test_spinning_shaft_forward_whirl_rises_as_the_exact_equation_says():
    """Gyroscopic split of a spinning uniform thick shaft (pinned-pinned): forward and
    backward modes 1 and 2 match the exact Timoshenko equation with
    ρI ω² -> ρI ω² ∓ ρI_p Ω ω (Richardson-extrapolated from 20 and 40 elements, see
    above); forward rises with speed, backward falls."""
    L, s = 0.4, TubeSection(0.12, 0.06, STEEL)
    systems = [pinned_on_stiff_springs(L, s, n) for n in (20, 40)]
    w0 = timoshenko_pinned_frequency(1, L, s)
    previous = None
    for spin in (0.3 * w0, 1.0 * w0):
        by_mesh = []
        for system in systems:
            modes = modal_analysis(system, omega_lp=spin, omega_hp=0.0, damped=False).modes
            by_mesh.append([[m.frequency_hz * 2 * math.pi for m in modes if m.whirl == kind][:2]
                            for kind in ("forward", "backward")])
        coarse, fine = np.array(by_mesh)
        fwd, bwd = (4 * fine - coarse) / 3
        for n in (1, 2):
            wf = timoshenko_pinned_frequency(n, L, s, spin, +1)
            wb = timoshenko_pinned_frequency(n, L, s, spin, -1)
            assert fwd[n - 1] == pytest.approx(wf, rel=1e-5)
            assert bwd[n - 1] == pytest.approx(wb, rel=1e-5)
            assert wb < timoshenko_pinned_frequency(n, L, s) < wf
        if previous is not None:
            assert fwd[0] > previous[0] and bwd[0] < previous[1]
        previous = (fwd[0], bwd[0])


def test_static_condensation_of_a_clamped_beam_is_the_tip_stiffness():
    """Guyan condensation to the tip of a clamped Euler-Bernoulli beam of 10 elements
    gives the exact cantilever stiffness EI/L³ [[12, −6L], [−6L, 4L²]] in (y, θz)."""
    L, s, n = 0.5, solid(0.04), 10
    system = constrained(build_system("beam", uniform_shaft(L, s, n, shear=False),
                                      4 * (n + 1), {}, []), node(0))
    tip = [system.n_dof - 4, system.n_dof - 1]         # (y, θz) of the last node
    kc = condensed_stiffness(system, tip)
    exact = s.EI / L**3 * np.array([[12, -6 * L], [-6 * L, 4 * L**2]])
    assert kc == pytest.approx(exact, rel=1e-6)
