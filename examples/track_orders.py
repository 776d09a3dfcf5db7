"""Track the 1x orders of a simulated run-up and read off the critical speeds.

    python examples/track_orders.py
"""

import numpy as np

from rig_nodes.analysis import find_critical_speeds, track_orders
from rig_nodes.analysis.sweep_correction import steady_state_estimates
from rig_nodes.model import RAD_S_PER_RPM, build_lumped, default_unbalances, load_rotor_config
from rig_nodes.sim import SimConfig, Simulator

cfg = load_rotor_config()
fs, lp = 2000.0, 3000.0 + 200.0 * np.arange(20000) / 2000.0   # LP 3000 -> 5000 at 200 r/min/s
speeds = np.column_stack([lp, 1.5 * lp]) * RAD_S_PER_RPM
sim = Simulator(build_lumped(cfg), default_unbalances(cfg),
                SimConfig(sample_rate_hz=fs, initial_speed=tuple(speeds[0]), seed=1))
block = sim.run(len(lp), speeds)
angles = {"lp": block.shaft[:, 0], "hp": block.shaft[:, 2]}  # shaft angles, rad
result = track_orders(block.probes_um, angles, fs, ["1xLP", "1xHP"],
                      channel_names=tuple(sim.probe_names))  # complex 0-pk per order/probe
criticals = [c for c in find_critical_speeds(result, orders=["1xLP"]) if c.probe == "D1_x"]
steady = steady_state_estimates(result, criticals)           # sweep taken out
for c in criticals:
    est = steady[(c.order, c.probe, c.time_s)]
    print(f"{c.order} {c.probe}: run-up peak {c.rpm:.1f} r/min, steady state "
          f"{est.rpm:.1f} +- {est.rpm_std:.1f} r/min, AF {c.amplification_factor:.1f}")
