"""Each fault kind against an independent integration of the physical equations.

The rig's simulator (linear modal kernel + the fault integrator's exponential
Adams-Bashforth stepping on the modes, rig_nodes/sim/faulted.py) and scipy
solve_ivp (DOP853, rtol 1e-9, on M, C, G, K and the fault's force law, no
modes) start from the same linear steady state at LP 3000 / HP 4500 r/min with
the fault acting from t = 0; over the second 0.2..1.2 s (an integer number of
cycles of every line) the 0-pk amplitude of every spectral line of every probe
that carries at least 1 % of the largest agree within 0.5 %.
"""

import numpy as np
import pytest
from fault_reference import lines, reference_probes, simulator_probes

from rig_nodes.faults import parse_fault
from rig_nodes.model.modal import RAD_S_PER_RPM

FS = 20000.0
OMEGA = (3000 * RAD_S_PER_RPM, 4500 * RAD_S_PER_RPM)
LINES_HZ = (25.0, 50.0, 75.0, 100.0, 125.0, 150.0, 200.0)   # ½x, 1x, 2x, 3x, 4x of LP; 1x HP

CASES = {
    "unbalance_change": "unbalance_change:disc=D1,amount_g_mm=150,phase_deg=30",
    "coupling_misalignment": "coupling_misalignment:parallel_um=200",
    # clearance below the 1x orbit at D2: contact every revolution, super-harmonics
    "rub": "rub:at=D2,clearance_um=20,offset_um=0,friction=0.2",
    # gap smaller than the side-load deflection at B1: the spring opens and closes
    "support_looseness": "support_looseness:support=B2,gap_um=5,preload_n=3000",  # B2: 1x crosses the kink
}


@pytest.mark.parametrize("kind", list(CASES))
def test_spectral_lines_agree_with_solve_ivp(lumped_default, kind):
    system, unbalances = lumped_default
    specs = [parse_fault(CASES[kind])]
    ref = reference_probes(system, unbalances, specs, OMEGA, 1.2, FS, 0.2)
    sim = simulator_probes(system, unbalances, specs, OMEGA, 1.2, FS, 0.2)
    a_ref, a_sim = lines(ref, FS, LINES_HZ), lines(sim, FS, LINES_HZ)
    main = a_ref >= 0.01 * a_ref.max()
    assert main.sum() >= 8                          # 1x LP and 1x HP on every probe at least
    err = np.abs(a_sim - a_ref)[main] / a_ref[main]
    assert err.max() < 0.005, (kind, err.max())
    print(f"{kind}: {main.sum()} lines, largest relative difference {err.max():.2e}")
