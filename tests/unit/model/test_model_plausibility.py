"""Values each in range can still make an absurd rotor: build_model refuses it with the
numbers; Campbell and unbalance code say "no critical speed in range" instead of failing."""

import copy
import math
import re

import numpy as np
import pytest

from rig_nodes.errors import ConfigError
from rig_nodes.model import RAD_S_PER_RPM, campbell, load_rotor_config
from rig_nodes.model import modal as modal_module
from rig_nodes.model import unbalance as unbalance_module
from rig_nodes.model.config import rotor_config_from_dict
from rig_nodes.model.plausibility import check_modes, natural_frequencies_hz
from rig_nodes.model.registry import build_model
from rig_nodes.model.unbalance import Unbalance, unbalance_response
from rig_nodes.paths import DEFAULT_ROTOR_CONFIG
from rig_nodes.validation import load_yaml

from simple_rotors import rigid_rotor

RAW = load_yaml(DEFAULT_ROTOR_CONFIG)


def scaled(k=1.0, m=1.0, c=1.0):
    """The default rotor with every stiffness x k, every mass and inertia x m and every
    damping x c: its undamped frequencies scale exactly by sqrt(k / m)."""
    d = copy.deepcopy(RAW)
    for disc in d["discs"].values():
        for key in ("mass", "diametral_inertia", "polar_inertia"):
            disc[key]["value"] *= m
    for section in ("supports", "inter_shaft_bearing"):
        for b in d[section].values():
            for key in ("ky", "kz", "k_theta"):
                if key in b:
                    b[key]["value"] *= k
            for key in ("cy", "cz"):
                b[key]["value"] *= c
    for section in ("connectors", "flexible_shafts"):
        for part in d[section].values():
            part["EI"]["value"] *= k
    return rotor_config_from_dict(d)


@pytest.fixture(scope="module")
def default_f():
    return natural_frequencies_hz(build_model("lumped", load_rotor_config()))


def test_default_rotor_frequencies_are_a_rotors(default_f):
    # Campbell at standstill: first pair ~57.8 Hz (Table 1's 3528 r/min forward
    # crossing is 58.8 Hz); the stiffest mode (B1 tilt) ~2.4 kHz.
    assert default_f[0] == pytest.approx(57.82, abs=0.01)
    assert 2000 < default_f[-1] < 3000


def test_stiff_supports_under_light_discs_are_refused(default_f):
    # Every value in range (B1 8e9 N/m, D4 6 g), but sqrt(40 / 1e-3) = 200 x the
    # default frequencies: the first mode at 11.6 kHz.
    cfg = scaled(k=40.0, m=1e-3, c=math.sqrt(40.0 * 1e-3))
    with pytest.raises(ConfigError) as err:
        build_model("lumped", cfg)
    text = str(err.value)
    assert f"the lowest natural frequency is {200 * default_f[0]:.4g} Hz" in text
    assert "above 10000 Hz" in text


def test_soft_supports_under_heavy_discs_are_refused(default_f):
    # Stiffness / 36, masses x 100: frequencies / 60, first mode 0.96 Hz, a static
    # sag g / w^2 of 27 cm.
    with pytest.raises(ConfigError) as err:
        build_model("lumped", scaled(k=1 / 36, m=100.0))
    f1 = default_f[0] / 60
    assert f"the lowest natural frequency is {f1:.4g} Hz, below 1 Hz" in str(err.value)
    assert f"static sag g/w^2 of {9.81 / (2 * math.pi * f1) ** 2:.3g} m" in str(err.value)


def test_a_stiffness_spread_the_eigen_solver_cannot_resolve_is_refused():
    # Rigid rotor (simple_rotors.rigid_rotor) on two 1e3 N/m springs with an absurd
    # diametral inertia of 1e-16 kg*m^2: bounce 7.0 Hz, pitch 1.8e8 Hz.
    m, jd, k1, k2, a, b = 1.0, 1e-16, 1e3, 1e3, 0.3, 0.2
    kyy, kyt, ktt = k1 + k2, k2 * b - k1 * a, k1 * a * a + k2 * b * b
    total, product = kyy / m + ktt / jd, (kyy * ktt - kyt ** 2) / (m * jd)
    w2_high = (total + math.sqrt(total ** 2 - 4 * product)) / 2
    w2_low = product / w2_high                  # (the stable root of the quadratic)
    spread = math.sqrt(w2_high / w2_low)
    assert spread == pytest.approx(2.6e7, rel=0.01)
    with pytest.raises(ConfigError) as err:
        check_modes(rigid_rotor(m=m, jd=jd, jp=jd, k1=k1, k2=k2, a=a, b=b))
    text = str(err.value)
    # (At this spread the solver's lowest frequency is good to a few % only: the point.)
    reported = float(re.search(r"a spread of ([0-9.e+]+);", text).group(1))
    assert reported == pytest.approx(spread, rel=0.05) and "above 1e+07" in text


def test_campbell_below_the_first_mode_has_no_critical_speed():
    system = build_model("lumped", load_rotor_config())
    result = campbell(system, np.linspace(0.0, 1000.0, 30) * RAD_S_PER_RPM)
    assert result.critical_speeds == []
    # 1xHP at 1500 r/min is 25 Hz, below the first mode (57.8 Hz).
    text = result.table()
    assert "no critical speed in range" in text and "reaches 25.0 Hz" in text
    assert "lowest mode is at 57.8 Hz" in text
    assert result.to_dict()["note"].startswith("no critical speed in range")


def test_campbell_of_an_overdamped_rotor_tracks_the_modes_that_can_resonate():
    # Supports damped at 1e6 N*s/m (in range): B2, B3, B5 and B4 overdamp the modes they
    # carry; the stiff B1 (fan pitch) and the HP shaft bending modes remain.
    system = build_model("lumped", scaled(c=5000.0))
    result = campbell(system, np.linspace(0.0, 8000.0, 60) * RAD_S_PER_RPM, n_modes=8)
    assert result.frequencies_hz.shape[1] == 6
    assert "6 of the 8 branches asked are tracked" in result.note
    assert np.all(result.damping_ratios < 1 / math.sqrt(2))
    assert result.critical_speeds == []   # what is left is above the 1x lines (> 450 Hz)
    assert result.frequencies_hz.min() > 8000 * 1.5 / 60


def test_campbell_asked_for_more_branches_than_the_model_has():
    system = build_model("lumped", load_rotor_config())
    result = campbell(system, np.linspace(0.0, 8000.0, 40) * RAD_S_PER_RPM, n_modes=20)
    assert result.frequencies_hz.shape[1] == 16           # 16 DOF: 16 oscillating modes
    assert "16 of the 20 branches" in result.note
    fwd = [round(c.lp_rpm) for c in result.critical("LP", "forward")]
    assert fwd[:2] == [3528, 4524]


def test_every_critical_speed_lies_on_its_excitation_line():
    system = build_model("fe", load_rotor_config())
    result = campbell(system, np.linspace(0.0, 20000.0, 150) * RAD_S_PER_RPM, n_modes=12)
    assert len(result.critical_speeds) > 10
    for c in result.critical_speeds:
        line = c.order * (c.lp_rpm if c.excitation == "LP" else c.hp_rpm) / 60
        assert c.frequency_hz == pytest.approx(line, rel=1e-3)


def test_batched_solvers_give_the_same_answer_in_small_batches(monkeypatch):
    system = build_model("fe", load_rotor_config())
    lp = np.linspace(0.0, 8000.0, 25) * RAD_S_PER_RPM
    whole = modal_module.eigen_batch(system, lp, 1.5 * lp)
    unb = [Unbalance("D2", 1e-4, 0.0), Unbalance("D4", 5e-5, 90.0)]
    response = unbalance_response(system, unb, lp)
    monkeypatch.setattr(modal_module, "EIG_BATCH_BYTES", 1)
    monkeypatch.setattr(unbalance_module, "SOLVE_BYTES", 1)
    parts = modal_module.eigen_batch(system, lp, 1.5 * lp)
    for (la, _), (lb, _) in zip(whole, parts):
        assert np.allclose(la, lb, rtol=1e-10)
    again = unbalance_response(system, unb, lp)
    for order in ("1xLP", "1xHP"):
        assert np.allclose(again.dof[order], response.dof[order], rtol=1e-10, atol=1e-18)


def test_calibration_searches_only_inside_the_stiffness_range(monkeypatch):
    # 9000 r/min needs B2 stiffer than any bearing (> 1e10 N/m): every trial stays in
    # the range, and the answer is that the target is out of reach.
    import rig_nodes.model.calibrate as cal
    from rig_nodes.errors import RigError
    tried = []
    original = cal.forward_lp_criticals

    def record(cfg, *args, **kwargs):
        tried.append(cfg.supports["B2"].ky)
        return original(cfg, *args, **kwargs)
    monkeypatch.setattr(cal, "forward_lp_criticals", record)
    with pytest.raises(RigError, match=r"did not reach the targets \[9000.0\] r/min"):
        cal.calibrate(load_rotor_config(), (9000.0,), ("B2",))
    assert max(tried) == pytest.approx(1e10, rel=1e-9) and max(tried) <= 1e10 * (1 + 1e-12)
    assert min(tried) >= 2.8e5 * (1 - 1e-6)                   # the default, searching upwards
