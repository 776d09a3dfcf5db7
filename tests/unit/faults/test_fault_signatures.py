"""Each fault's known signature in the simulated probes (lumped model, constant speeds).

Only the LP unbalance acts here (the default D2 one), so every line is an LP
order: with the HP unbalance too, 1xHP - 1xLP coincides with 0.5xLP at the
rig's ratio 1.5. Lines are 0-pk of the full spectrum of the D2 probe pair
(z = x + i y: forward whirl at +f, backward at -f) over an integer number of
cycles of every line. Twice the first critical speed: the first 1xLP forward
critical is 3528 r/min (Table 1); running at 7400 r/min (2.1x) a free mode near
62 Hz lies close to 1/2x.
"""

import numpy as np
import pytest

from rig_nodes.faults import parse_fault
from rig_nodes.model.modal import RAD_S_PER_RPM
from rig_nodes.sim import SimConfig, Simulator
from rig_nodes.sim.simulator import SimulationDiverged

FS = 20000.0


@pytest.fixture(scope="module")
def lp_only(lumped_default):
    system, unbalances = lumped_default
    return system, [u for u in unbalances if system.discs[u.disc].rotor == "LP"]


def whirl(rotor, fault, lp_rpm, settle_s=3.0, record_s=3.0, probe="D2"):
    """(z, t, f1): the probe pair's complex signal after settling, and the 1x frequency."""
    system, unbalances = rotor
    omega = (lp_rpm * RAD_S_PER_RPM, 1.5 * lp_rpm * RAD_S_PER_RPM)
    sim = Simulator(system, unbalances, SimConfig(initial_speed=omega),
                    faults=[parse_fault(fault)] if fault else None)
    sim.set_setpoint(*omega)
    sim.run(round(settle_s * FS))
    names = [c.name for c in system.probe_channels]
    i = names.index(f"{probe}_x")
    p = sim.run(round(record_s * FS)).probes_um
    return p[:, i] + 1j * p[:, i + 1], np.arange(len(p)) / FS, lp_rpm / 60.0


def line(z, t, f):
    """0-pk whirl amplitude at f (Hz; negative: backward)."""
    return abs(np.mean(z * np.exp(-2j * np.pi * f * t)))


def test_misalignment_gives_2x(lp_only):
    healthy = whirl(lp_only, None, 3000)
    z, t, f1 = whirl(lp_only, "coupling_misalignment", 3000)
    assert line(z, t, 2 * f1) > 0.2 * line(z, t, f1)
    assert line(z, t, 2 * f1) > 1e4 * line(*healthy[:2], 2 * healthy[2])
    assert line(z, t, 2 * f1) > 10 * line(z, t, -2 * f1)           # the 2x forcing turns forward
    # the force is exactly 2x: no 3x, no 1/2x
    assert line(z, t, 3 * f1) < 1e-6 * line(z, t, 2 * f1)
    assert line(z, t, f1 / 2) < 1e-6 * line(z, t, 2 * f1)


def test_partial_rub_gives_super_harmonics(lp_only):
    healthy = whirl(lp_only, None, 3000)
    z, t, f1 = whirl(lp_only, "rub", 3000)          # defaults: 30 um clearance, 25 um offset
    one = line(z, t, f1)
    for n in (2, 3):
        both = line(z, t, n * f1) + line(z, t, -n * f1)
        assert both > 5e-3 * one, n
        assert both > 1e3 * (line(*healthy[:2], n * f1) + line(*healthy[:2], -n * f1)), n


def test_partial_rub_near_twice_a_critical_gives_half_x(lp_only):
    z, t, f1 = whirl(lp_only, "rub", 7400)
    half = line(z, t, f1 / 2) + line(z, t, -f1 / 2)
    assert half > 0.1 * line(z, t, f1)
    healthy = whirl(lp_only, None, 7400)
    assert line(*healthy[:2], healthy[2] / 2) < 1e-6 * half
    away = whirl(lp_only, "rub", 5400, record_s=5.0)   # far from twice a critical: no 1/2x
    assert line(*away[:2], away[2] / 2) < 1e-3 * line(*away[:2], away[2])


def test_full_annular_rub_whirls_backward(lp_only):
    """Concentric casing, clearance well inside the 1x orbit (~11 um at D2), friction 0.3:
    the rotor stays in contact and the friction drives a backward whirl at a backward
    mode (about -65 Hz); it grows (dry whip) until the simulator stops it."""
    z, t, f1 = whirl(lp_only, "rub:clearance_um=5,offset_um=0,friction=0.3", 3000,
                     settle_s=0.2, record_s=0.6)
    spectrum = np.fft.fft(z) / len(z)
    freqs = np.fft.fftfreq(len(z), 1 / FS)
    non_sync = (np.abs(np.abs(freqs) - f1) > 5) & (np.abs(freqs) < 400)
    peak = freqs[np.argmax(np.abs(spectrum) * non_sync)]
    assert -75 < peak < -50
    assert line(z, t, peak) > 0.1 * line(z, t, f1)
    assert line(z, t, peak) > 10 * line(z, t, -peak)
    with pytest.raises(SimulationDiverged, match="diverged"):
        whirl(lp_only, "rub:clearance_um=5,offset_um=0,friction=0.3", 3000, settle_s=3.0)


def test_looseness_gives_half_x_and_harmonics(lp_only):
    """Defaults: the fan support B1 free inside a 5 um gap, a 5 N side load, so the 1x
    orbit opens and closes it: a 1/2x sub-harmonic and 2x, 3x lines at the fan (D1).
    The motion is chaotic (a 1e-4 change of the unbalance moves 1/2x between 7 and 20 %
    of 1x, 2x 8-10 %, 3x 3.5-5.5 %): the thresholds lie below that spread."""
    z, t, f1 = whirl(lp_only, "support_looseness", 7400, probe="D1")
    one = line(z, t, f1)
    healthy = whirl(lp_only, None, 7400, probe="D1")
    for order, share in ((0.5, 0.05), (2, 0.02), (3, 0.005)):
        both = line(z, t, order * f1) + line(z, t, -order * f1)
        assert both > share * one, order
        assert both > 1e4 * (line(*healthy[:2], order * f1)
                             + line(*healthy[:2], -order * f1)), order


def test_unbalance_change_steps_the_1x(lp_only):
    """Blade loss at 1.0 s: the 1x amplitude after the transient is the linear sum of
    the two unbalances (the model is linear without contact)."""
    before = whirl(lp_only, None, 3000)
    z, t, f1 = whirl(lp_only, "unbalance_change:disc=D2,amount_g_mm=100,phase_deg=0@1.0", 3000)
    # the added 100 g mm at 0 deg doubles the D2 unbalance (1e-4 kg m at 0 deg)
    assert line(z, t, f1) == pytest.approx(2 * line(*before[:2], before[2]), rel=1e-3)
