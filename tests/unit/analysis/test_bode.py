"""Bode/polar data, critical speeds, API 684 AF and separation margin, plots."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from rig_nodes.analysis import (
    Quality,
    bode_curve,
    find_critical_speeds,
    required_separation_margin_pct,
    separation_margin_pct,
    track_orders,
)
from rig_nodes.errors import RigError
from rig_nodes.testing import synthetic as sy

FS = 2000.0
F_N = 50.0                 # Hz: natural frequency, 3000 r/min
ZETA = 0.05


def sdof_run(zeta=ZETA, f0=10.0, f1=90.0, duration=20.0, seed=0, noise=0.1,
             response=None, cut_s=None):
    """Probes x, y on a single-DOF rotor swept f0 -> f1 (Hz) at a constant rate:
    4 Hz/s, slow against the squared half-power width (2 zeta f_n)^2 = 25 Hz^2,
    so the steady-state response along the sweep is physical.  `cut_s`: the record
    ends there (the sweep as planned, the recording stopped)."""
    t = np.arange(int((duration if cut_s is None else cut_s) * FS)) / FS
    lp, w = sy.ramp_angle(t, f0, f1, duration), sy.ramp_speed(t, f0, f1, duration)
    a = response(w) if response else sy.sdof_unbalance_response(w, 2 * math.pi * F_N, zeta,
                                                               10.0, 0.5)
    rng = np.random.default_rng(seed)
    sig = np.column_stack([sy.harmonic(lp, 1, a), sy.harmonic(lp, 1, a * np.exp(-0.5j * math.pi))])
    sig += noise * rng.standard_normal(sig.shape)
    return track_orders(sig, {"lp": lp}, FS, ["1xLP"], channel_names=["P1_x", "P1_y"])


def exact_half_power_af(zeta):
    """AF of |r^2 / (1 - r^2 + 2 i zeta r)| from its exact half-power points."""
    mag = lambda r: r * r / abs(1 - r * r + 2j * zeta * r)           # noqa: E731
    rp = sy.sdof_peak_ratio(zeta)
    level = mag(rp) / math.sqrt(2)
    r1 = brentq(lambda r: mag(r) - level, 0.3, rp)
    r2 = brentq(lambda r: mag(r) - level, rp, 3.0)
    return rp / (r2 - r1), 10.0 * mag(rp)


@pytest.mark.parametrize("direction", ["run-up", "coast-down"])
def test_critical_speed_and_af_of_a_single_dof_resonance(direction):
    f0, f1 = (10.0, 90.0) if direction == "run-up" else (90.0, 10.0)
    res = sdof_run(f0=f0, f1=f1)
    found = find_critical_speeds(res, (4000.0, 4800.0))
    assert [c.probe for c in found] == ["P1_x", "P1_y"]
    af_exact, peak_exact = exact_half_power_af(ZETA)
    for cs in found:
        assert cs.order == "1xLP" and cs.direction == direction and cs.unit == "um"
        # amplitude peak at wn / sqrt(1 - 2 zeta^2), phase midway at wn
        assert cs.rpm == pytest.approx(60 * F_N * sy.sdof_peak_ratio(ZETA), rel=0.005)
        assert cs.rpm_phase == pytest.approx(60 * F_N, rel=0.005)
        assert cs.amplification_factor == pytest.approx(af_exact, rel=0.02)
        assert cs.amplification_factor == pytest.approx(1 / (2 * ZETA), rel=0.03)
        assert cs.peak_amplitude_0pk == pytest.approx(peak_exact, rel=0.01)
        assert cs.peak_amplitude_pkpk == pytest.approx(2 * cs.peak_amplitude_0pk)
        # a resonance turns the phase lag by ~90 deg between the half-power points,
        # increasing on the way up, decreasing on the way down
        assert abs(cs.phase_change_deg) == pytest.approx(90.0, abs=5.0)
        assert math.copysign(1, cs.phase_change_deg) == (1 if direction == "run-up" else -1)
        assert cs.is_resonance and cs.flags == 0 and cs.reasons == ()
        # below the 4000 r/min minimum speed: SM = (4000 - Nc) / 4000, required
        # min(16, 17 (1 - 1/(AF - 1.5))) %
        assert cs.separation_margin_pct == pytest.approx(100 * (4000 - cs.rpm) / 4000)
        assert cs.required_margin_pct == pytest.approx(
            min(16.0, 17 * (1 - 1 / (cs.amplification_factor - 1.5))))
        assert cs.margin_ok is True


@pytest.mark.parametrize("zeta", [0.03, 0.1])
def test_af_tracks_damping(zeta):
    res = sdof_run(zeta=zeta, duration=40.0 if zeta < 0.05 else 20.0)
    (cs, _) = find_critical_speeds(res)
    af_exact, _ = exact_half_power_af(zeta)
    assert cs.amplification_factor == pytest.approx(af_exact, rel=0.03)
    assert cs.rpm == pytest.approx(60 * F_N * sy.sdof_peak_ratio(zeta), rel=0.005)
    assert cs.separation_margin_pct is None and cs.margin_ok is None


def test_peak_without_phase_change_is_not_a_critical_speed():
    """A Gaussian amplitude bump at constant phase (e.g. a beat or a structural
    resonance seen through a bracket) has half-power points but no phase turn."""
    bump = lambda w: (1.0 + 4.0 * np.exp(-((w / (2 * math.pi) - 50.0) / 4.0) ** 2)) \
        * np.exp(0.3j)                                                   # noqa: E731
    res = sdof_run(response=bump)
    assert find_critical_speeds(res) == []
    rejected = find_critical_speeds(res, include_rejected=True)
    assert len(rejected) == 2
    for cs in rejected:
        assert not cs.is_resonance and abs(cs.phase_change_deg) < 2.0
        assert cs.reasons == ("no phase turn",)
        assert cs.rpm == pytest.approx(3000.0, rel=0.005)


def hold_approach_run(seed=0):
    """A ramp 10 -> 50 Hz at 4 Hz/s, then the drive settling exponentially (0.2 s) onto a
    51 Hz hold, and at 12 s, at the hold, a transient: the 1x amplitude swells 2 -> 12 um
    and back while its phase turns by 180 deg (a rub, a start transient decaying).  The
    speed still creeps up (monotonic), so the peak has half-power points 0.0003 r/min
    apart: before the fix it was reported as a critical speed with an AF of 10^7."""
    t = np.arange(int(16.0 * FS)) / FS
    f = np.where(t < 10.0, 10.0 + 4.0 * t, 51.0 - np.exp(-(t - 10.0) / 0.2))
    lp = 2 * math.pi * np.cumsum(f) / FS
    bump = np.exp(-((t - 12.0) / 0.5) ** 2)
    a = (2.0 + 10.0 * bump) * np.exp(1j * (0.3 + 0.5 * math.pi * np.tanh((t - 12.0) / 0.3)))
    rng = np.random.default_rng(seed)
    sig = np.column_stack([sy.harmonic(lp, 1, a), sy.harmonic(lp, 1, a * np.exp(-0.5j * math.pi))])
    sig += 0.1 * rng.standard_normal(sig.shape)
    return track_orders(sig, {"lp": lp}, FS, ["1xLP"], channel_names=["P1_x", "P1_y"])


@pytest.mark.parametrize("case", ["hold approach", "end of data", "noise"])
def test_a_peak_the_sweep_did_not_make_is_not_a_critical_speed(case):
    if case == "hold approach":
        res, want = hold_approach_run(), {"not swept", "absurd AF"}
    elif case == "end of data":
        # the sdof sweep (4 Hz/s) stopped 0.25 s after the upper half-power point (52.6 Hz
        # at 10.65 s): the band reaches into the last settling time 1/B = 0.5 s
        res, want = sdof_run(cut_s=10.9), {"data edge"}
    else:
        # 0.02 um of 1x in 0.1 um probe noise (estimate sigma ~0.004 um): noise peaks
        res, want = sdof_run(response=lambda w: 0.02 * np.exp(0.3j) * np.ones_like(w)), \
            {"noise"}
    assert find_critical_speeds(res) == []
    rejected = find_critical_speeds(res, include_rejected=True)
    assert rejected
    for cs in rejected:
        assert not cs.is_resonance and want <= set(cs.reasons), cs
        assert cs.separation_margin_pct is None and cs.margin_ok is None
    if case == "hold approach":
        (cs,) = [c for c in rejected if c.probe == "P1_x"]
        assert cs.amplification_factor > 1e4 and cs.rpm == pytest.approx(51 * 60, abs=0.1)
        assert abs(cs.phase_change_deg) > 45.0       # it would have passed the phase test


@pytest.mark.parametrize("af, below, above", [
    (1.8, 0.0, 0.0),                       # critically damped: no margin required
    (2.49, 0.0, 0.0),
    (3.0, 17 * (1 - 1 / 1.5), 10 + 17 * (1 - 1 / 1.5)),   # 5.667 / 15.667
    (10.0, 17 * (1 - 1 / 8.5), 10 + 17 * (1 - 1 / 8.5)),  # 15.0 / 25.0
    (20.0, 16.0, 26.0),                    # capped
])
def test_api684_required_separation_margin(af, below, above):
    assert required_separation_margin_pct(af, "below") == pytest.approx(below)
    assert required_separation_margin_pct(af, "above") == pytest.approx(above)


def test_separation_margin_relative_to_the_operating_range():
    assert separation_margin_pct(3000.0, (4000.0, 5000.0)) == (pytest.approx(25.0), "below")
    assert separation_margin_pct(6000.0, (4000.0, 5000.0)) == (pytest.approx(20.0), "above")
    assert separation_margin_pct(4400.0, (4000.0, 5000.0)) == (pytest.approx(-10.0), "below")
    assert separation_margin_pct(4900.0, (4000.0, 5000.0)) == (pytest.approx(-2.0), "above")


def test_margin_violation_is_reported():
    res = sdof_run()
    for cs in find_critical_speeds(res, (3200.0, 4000.0)):
        # 3008 r/min is 6 % below 3200 r/min; AF ~ 10 needs 15 %
        assert cs.separation_margin_pct == pytest.approx(100 * (3200 - cs.rpm) / 3200)
        assert cs.required_margin_pct > 14.0 and cs.margin_ok is False


def test_peak_inside_a_flagged_window_is_reported_with_the_flag():
    """The 1xLP resonance at 3000 r/min is crossed by the 1xHP line (HP at 50 Hz)."""
    duration = 20.0
    t = np.arange(int(duration * FS)) / FS
    lp, w = sy.ramp_angle(t, 10, 90, duration), sy.ramp_speed(t, 10, 90, duration)
    hp = sy.ramp_angle(t, 48, 52, duration)
    a = sy.sdof_unbalance_response(w, 2 * math.pi * F_N, ZETA, 10.0)
    sig = sy.harmonic(lp, 1, a) + sy.harmonic(hp, 1, 2.0)
    res = track_orders(sig, {"lp": lp, "hp": hp}, FS, ["1xLP", "1xHP"])
    (cs,) = find_critical_speeds(res, orders=["1xLP"])
    assert cs.flags & Quality.ORDERS_TOO_CLOSE
    assert "ORDERS_TOO_CLOSE" in cs.flag_names
    assert cs.to_dict()["flag_names"] == cs.flag_names


def test_bode_curve_conventions():
    res = sdof_run()
    cv = bode_curve(res, "1xLP", "P1_y")
    k, c = res.order_index("1xLP"), res.channel_index("P1_y")
    np.testing.assert_array_equal(cv.amplitude_pkpk, 2 * np.abs(res.amplitude[:, k, c]))
    np.testing.assert_allclose(cv.phase_lag_deg, res.phase_lag_deg[:, k, c])
    # unwrapped lag: continuous, and equal to the wrapped one modulo 360
    assert np.abs(np.diff(cv.phase_lag_unwrapped_deg)).max() < 10.0
    np.testing.assert_allclose(np.mod(cv.phase_lag_unwrapped_deg, 360.0), cv.phase_lag_deg,
                               atol=1e-9)
    # probe y lags probe x by 90 deg (forward orbit) at every speed where the
    # amplitude (>= 2 um) is well above the 0.1 um noise
    lag_x = bode_curve(res, "1xLP", "P1_x").phase_lag_deg
    ok = (res.quality[:, 0, 0] == 0) & (cv.amplitude_0pk >= 2.0)
    assert ok.mean() > 0.5
    assert np.allclose(np.mod(cv.phase_lag_deg - lag_x, 360.0)[ok], 90.0, atol=0.5)


def test_plots_are_written_with_units(tmp_path):
    res = sdof_run(duration=10.0)
    crit = find_critical_speeds(res)
    figs = {
        "bode": res.plot_bode(tmp_path / "bode.png", criticals=crit,
                              operating_range_rpm=(4000, 4800)),
        "polar": res.plot_polar(tmp_path / "polar.png", amplitude="0pk"),
        "map": res.plot_order_map(tmp_path / "map.png", channel="P1_x"),
    }
    for name in ("bode", "polar", "map"):
        data = (tmp_path / f"{name}.png").read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000
    bode_amp, bode_phase = figs["bode"].axes[:2]
    assert "um pk-pk" in bode_amp.get_ylabel() and "r/min" in bode_phase.get_xlabel()
    assert "Bently" in bode_phase.get_ylabel()
    assert "um 0-pk" in figs["polar"].axes[0].get_title()
    assert "um pk-pk" in figs["map"].axes[1].get_ylabel()


def test_bad_derived_input_is_named():
    res = sdof_run(duration=4.0)
    with pytest.raises(RigError, match=r"operating_range_rpm = \(5000, 4000\)"):
        find_critical_speeds(res, (5000, 4000))
    with pytest.raises(RigError, match=r"operating_range_rpm\[0\] = -1"):
        find_critical_speeds(res, (-1, 4000))
    with pytest.raises(RigError, match=r"operating_range_rpm = 4000"):
        find_critical_speeds(res, 4000)
    with pytest.raises(RigError, match=r"order = '1xHP': not tracked; tracked orders: 1xLP"):
        bode_curve(res, "1xHP", "P1_x")
    with pytest.raises(RigError, match=r"channel = 'P9_x': unknown"):
        bode_curve(res, "1xLP", "P9_x")
    with pytest.raises(RigError, match=r"side = 'inside'"):
        required_separation_margin_pct(3.0, "inside")
    with pytest.raises(RigError, match=r"min_phase_change_deg = 200"):
        find_critical_speeds(res, min_phase_change_deg=200)
    with pytest.raises(RigError, match=r"amplitude = 'rms'"):
        res.plot_bode("/tmp/never.png", amplitude="rms")


def test_peak_prominence_equals_scipy_find_peaks():
    from scipy.signal import find_peaks

    from rig_nodes.analysis.bode import peaks_with_prominence
    rng = np.random.default_rng(3)
    cases = [rng.standard_normal(500), np.cumsum(rng.standard_normal(2000)),
             np.round(np.sin(np.linspace(0, 20, 400)) * 5) + np.linspace(0, 1, 400)]
    for x in cases:
        peaks, prom = peaks_with_prominence(x)
        ref, props = find_peaks(x, prominence=0.0)
        assert np.array_equal(peaks, ref)
        assert np.allclose(prom, props["prominences"], rtol=0, atol=1e-12)
