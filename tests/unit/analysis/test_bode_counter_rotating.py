"""Critical speeds of a counter-rotating shaft (speeds < 0 in the Bode data): the same
resonance as on a co-rotating shaft, found on the speed magnitude, reported signed,
with the API 684 amplification factor of the closed form AF = 1/(2ζ) (ζ small)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rig_nodes.analysis.bode import BodeCurve, critical_speeds_of_curve
from rig_nodes.analysis.orders import Order
from rig_nodes.testing.synthetic import sdof_peak_ratio, sdof_unbalance_response

ZETA, NC_RPM = 0.02, 3400.0


def run_up(sign: float) -> BodeCurve:
    """A sweep of |speed| 2400 -> 4400 r/min at 100 r/min/s through an SDOF resonance;
    sign -1: the shaft turns backward (its phase, like its speed, mirrored)."""
    t = np.linspace(0.0, 20.0, 4001)
    speed = 2400.0 + 100.0 * t
    z = sdof_unbalance_response(speed, NC_RPM, ZETA, 10.0)
    return BodeCurve(Order("hp", 1), "D4_x", "um", t, sign * speed,
                     z if sign > 0 else np.conj(z), np.zeros(len(t), dtype=np.uint8))


def test_a_backward_shaft_has_the_same_critical_speed_signed():
    fwd = [c for c in critical_speeds_of_curve(run_up(1.0), None, 45.0) if c.is_resonance]
    bwd = [c for c in critical_speeds_of_curve(run_up(-1.0), None, 45.0) if c.is_resonance]
    assert len(fwd) == len(bwd) == 1
    f, b = fwd[0], bwd[0]
    assert f.rpm == pytest.approx(NC_RPM * sdof_peak_ratio(ZETA), rel=1e-4)
    assert b.rpm == pytest.approx(-f.rpm, rel=1e-12)
    assert b.direction == f.direction == "run-up"          # |speed| rises
    assert b.amplification_factor == pytest.approx(f.amplification_factor, rel=1e-12)
    assert f.amplification_factor == pytest.approx(1 / (2 * ZETA), rel=0.02)
    assert b.half_power_rpm == pytest.approx(tuple(sorted(-x for x in f.half_power_rpm)))
    assert abs(b.phase_change_deg) == pytest.approx(abs(f.phase_change_deg), rel=1e-9)
    assert abs(f.phase_change_deg) == pytest.approx(90.0, abs=3.0)
    assert not math.isnan(b.rpm_phase) and b.rpm_phase == pytest.approx(-f.rpm_phase)
