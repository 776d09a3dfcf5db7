"""The shipped default reproduces the paper: Table 1 and the mode characters of Section 3."""

import numpy as np
import pytest

from rig_nodes.model import RAD_S_PER_RPM, build_lumped, campbell, load_rotor_config, modal_analysis

# Section 3, in this project's vocabulary (rig_nodes/model/characters.py):
PAPER_MODES = ["LPT bending + HP translation",          # 1st: LPT bending, HP translation
               "LPT bending + HP pitch",                # 2nd: LPT bending, HP pitching
               "fan pitch + LPT bending + HP pitch"]    # 3rd: fan pitch, LPT bending, HP pitch
TABLE_1 = [3528.0, 4524.0]


@pytest.fixture(scope="module")
def system():
    return build_lumped(load_rotor_config())


@pytest.fixture(scope="module")
def sweep(system):
    return campbell(system, np.linspace(0, 8000, 200) * RAD_S_PER_RPM)


def test_table1_first_two_forward_1xlp_critical_speeds(sweep):
    forward = sweep.critical("LP", "forward")
    assert [c.lp_rpm for c in forward[:2]] == pytest.approx(TABLE_1, rel=1e-5)
    assert [c.mode for c in forward[:2]] == PAPER_MODES[:2]
    assert all(c.hp_rpm == pytest.approx(1.5 * c.lp_rpm) for c in forward)


def test_first_three_modes_have_the_papers_characters(system, sweep):
    standstill = [m for m in modal_analysis(system).modes if m.whirl == "forward"]
    assert [m.character for m in standstill[:3]] == PAPER_MODES
    for c, expected in zip(sweep.critical("LP", "forward"), PAPER_MODES):
        assert c.mode == expected


def test_forward_and_backward_coincide_at_standstill(system):
    modes = modal_analysis(system).modes
    for bwd, fwd in zip(modes[0::2], modes[1::2]):
        assert (bwd.whirl, fwd.whirl) == ("backward", "forward")
        assert fwd.frequency_hz == pytest.approx(bwd.frequency_hz, rel=1e-9)


def test_split_grows_with_speed_forward_above_backward(sweep):
    f, whirl = sweep.frequencies_hz, sweep.whirl()
    # Pair branches by their standstill frequency: (backward, forward) per pair.
    for j in range(0, 6, 2):
        jb, jf = (j, j + 1) if whirl[1, j] == "backward" else (j + 1, j)
        split = f[:, jf] - f[:, jb]
        assert abs(split[0]) < 1e-6 * f[0, jf]
        assert np.all(np.diff(split[1:]) > 0)
        assert np.all(split[1:] > 0)


def test_tracking_keeps_branches_continuous_and_whirl_constant(sweep):
    f = sweep.frequencies_hz
    # A swap puts a kink of the size of the gap between two branches (several Hz
    # here) into a branch; tracked branches bend smoothly (second difference per
    # 40 r/min step: a few mHz).
    assert np.abs(np.diff(f, 2, axis=0)).max() < 0.05
    w = sweep.whirl()
    assert all(len(set(w[1:, j])) == 1 for j in range(f.shape[1]))


def test_critical_speeds_do_not_depend_on_the_grid(system, sweep):
    coarse = campbell(system, np.linspace(0, 8000, 41) * RAD_S_PER_RPM)
    assert len(coarse.critical_speeds) == len(sweep.critical_speeds)
    for a, b in zip(coarse.critical_speeds, sweep.critical_speeds):
        assert (a.excitation, a.whirl) == (b.excitation, b.whirl)
        assert a.lp_rpm == pytest.approx(b.lp_rpm, rel=1e-7)


def test_critical_speed_is_where_the_mode_meets_the_line(system, sweep):
    for c in sweep.critical_speeds:
        speed = c.lp_rpm if c.excitation == "LP" else c.hp_rpm
        assert c.frequency_hz == pytest.approx(c.order * speed / 60, rel=1e-7)
        lp = c.lp_rpm * RAD_S_PER_RPM
        modes = modal_analysis(system, lp, 1.5 * lp).modes
        assert min(abs(m.frequency_hz - c.frequency_hz) for m in modes) < 1e-6 * c.frequency_hz


def test_hp_law_and_ratio_change_the_hp_crossings_only_through_hp_speed(system):
    lp = np.linspace(0, 8000, 60) * RAD_S_PER_RPM
    by_ratio = campbell(system, lp, ratio=1.3)
    by_law = campbell(system, lp, hp_law=lambda w: 1.3 * np.asarray(w))
    assert [c.lp_rpm for c in by_ratio.critical_speeds] == pytest.approx(
        [c.lp_rpm for c in by_law.critical_speeds], rel=1e-9)
    # The HP-pitch mode is stiffened by HP spin: a slower HP lowers its crossing.
    assert by_ratio.critical("LP", "forward")[1].lp_rpm < 4524.0 - 50


def test_log_decrement_matches_damping_ratio(system):
    for m in modal_analysis(system, 300.0).modes[:6]:
        z = m.damping_ratio
        assert 0.01 < z < 0.1
        assert m.log_decrement == pytest.approx(2 * np.pi * z / np.sqrt(1 - z * z))
        assert m.eigenvalue_modulus_hz * np.sqrt(1 - z * z) == pytest.approx(m.frequency_hz)
