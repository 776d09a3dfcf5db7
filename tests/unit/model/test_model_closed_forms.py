"""The model machinery against closed-form rotors (Jeffcott, rigid rotor on springs)."""

import math

import numpy as np
import pytest

from rig_nodes.model.modal import modal_analysis
from rig_nodes.model.unbalance import Unbalance, unbalance_response

from simple_rotors import gyroscopic_pitch, jeffcott, nearest, rigid_rotor, rigid_rotor_frequencies


def angle_diff(a, b):
    return (a - b + 180.0) % 360.0 - 180.0


def test_jeffcott_natural_frequencies_match_closed_form():
    m, EI, L, jd = 10.0, 2.0e4, 0.8, 0.05
    res = modal_analysis(jeffcott(m=m, EI=EI, L=L, jd=jd))
    w_bounce = math.sqrt(48 * EI / L**3 / m)
    w_tilt = math.sqrt(12 * EI / L / jd)
    f = [mode.frequency_hz * 2 * math.pi for mode in res.modes]
    assert f[0] == pytest.approx(w_bounce, rel=1e-9)
    assert f[1] == pytest.approx(w_bounce, rel=1e-9)        # y and z: a degenerate pair
    assert f[2] == pytest.approx(w_tilt, rel=1e-9)


def test_jeffcott_translation_unaffected_by_speed_and_whirl_is_circular():
    sys_ = jeffcott()
    w0 = math.sqrt(48 * 2.0e4 / 0.8**3 / 10.0)
    res = modal_analysis(sys_, omega_lp=500.0, omega_hp=0.0)
    bounce = [m for m in res.modes if abs(m.frequency_hz * 2 * math.pi - w0) < 1e-6 * w0]
    assert len(bounce) == 2
    assert sorted(m.whirl for m in bounce) == ["backward", "forward"]
    assert all(min(m.forward_fraction, 1 - m.forward_fraction) < 1e-9 for m in bounce)


def test_jeffcott_unbalance_response_and_phase_convention():
    """|Y| = UΩ²/√((k − mΩ²)² + (cΩ)²); response lags the heavy spot by atan2(cΩ, k − mΩ²)."""
    m, EI, L, c = 10.0, 2.0e4, 0.8, 150.0
    k = 48 * EI / L**3
    wn = math.sqrt(k / m)
    sys_ = jeffcott(m=m, EI=EI, L=L, c=c)
    U, beta = 2e-4, 30.0
    speeds = np.array([0.3, 0.9, 1.0, 1.1, 3.0]) * wn
    res = unbalance_response(sys_, [Unbalance("J", U, beta)], speeds, hp_speeds=0.0)
    z = res.probes("1xLP")
    for i, w in enumerate(speeds):
        amp = U * w**2 / math.hypot(k - m * w**2, c * w)
        lag = math.degrees(math.atan2(c * w, k - m * w**2))      # 0 below, 90 at, 180 above
        assert abs(z[i, 0]) == pytest.approx(amp, rel=1e-9)
        # math phase: heavy-spot angle minus the lag; the y probe (_y) is 90° behind x.
        assert angle_diff(np.degrees(np.angle(z[i, 0])), beta - lag) == pytest.approx(0, abs=1e-7)
        assert angle_diff(np.degrees(np.angle(z[i, 1])), beta - lag - 90) == pytest.approx(0, abs=1e-7)
    b = res.bode("J_x")
    # Bently lag relative to the keyphasor (heavy spot at 30°): lag = (−φ) mod 360.
    assert b["phase_lag_deg"][2] == pytest.approx((90 - beta) % 360, abs=1e-6)
    assert b["amplitude_pkpk"][2] == pytest.approx(2 * b["amplitude_0pk"][2])


@pytest.mark.parametrize("k1,k2,a,b", [(2e6, 3e6, 0.3, 0.2), (2e6, 5e6, 0.3, 0.2)])
def test_rigid_rotor_bounce_and_pitch_at_standstill(k1, k2, a, b):
    m, jd = 20.0, 0.4
    res = modal_analysis(rigid_rotor(m=m, jd=jd, k1=k1, k2=k2, a=a, b=b))
    expected = rigid_rotor_frequencies(m, jd, k1, k2, a, b)
    got = sorted({round(md.frequency_hz * 2 * math.pi, 6) for md in res.modes})
    assert got == pytest.approx(expected, rel=1e-8)


def test_rigid_rotor_gyroscopic_split_has_the_right_sign():
    """Uncoupled (k1 a = k2 b): pitch splits as Jd ω² ∓ Jp Ω ω − kθ = 0; the mode the
    model calls forward is the stiffened one and its frequency grows with speed."""
    m, jd, jp, a, b = 20.0, 0.4, 0.6, 0.3, 0.2
    k1, k2 = 2e6, 3e6                      # k1 a = k2 b = 6e5
    kt = k1 * a**2 + k2 * b**2
    sys_ = rigid_rotor(m=m, jd=jd, jp=jp, k1=k1, k2=k2, a=a, b=b)
    previous_split = 0.0
    for omega in (100.0, 400.0, 1000.0):
        res = modal_analysis(sys_, omega_lp=omega, omega_hp=0.0)
        wf, wb = gyroscopic_pitch(jd, jp, kt, omega)
        pitch = [md for md in res.modes if md.frequency_hz * 2 * math.pi > math.sqrt(kt / jd) * 0.3
                 and abs(md.frequency_hz * 2 * math.pi - math.sqrt((k1 + k2) / m)) > 1.0]
        fwd = [md.frequency_hz * 2 * math.pi for md in pitch if md.whirl == "forward"]
        bwd = [md.frequency_hz * 2 * math.pi for md in pitch if md.whirl == "backward"]
        assert nearest(fwd, wf) == pytest.approx(wf, rel=1e-9)
        assert nearest(bwd, wb) == pytest.approx(wb, rel=1e-9)
        assert wf - wb > previous_split
        previous_split = wf - wb
