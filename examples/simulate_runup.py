"""Simulate a run-up of the default rotor (time domain) and print the probe response.

    python examples/simulate_runup.py
"""

import numpy as np

from rig_nodes.model import RAD_S_PER_RPM, build_lumped, default_unbalances, load_rotor_config
from rig_nodes.sim import SimConfig, Simulator

cfg = load_rotor_config()
system, unbalances = build_lumped(cfg), default_unbalances(cfg)
fs, rate = 2000.0, 200.0                        # sample rate Hz; LP ramp r/min/s
lp = 2500.0 + rate * np.arange(int(10.0 * fs)) / fs          # LP 2500 -> 4500 r/min in 10 s
speeds = np.column_stack([lp, 1.5 * lp]) * RAD_S_PER_RPM     # (LP, HP) rad/s per sample
sim = Simulator(system, unbalances, SimConfig(sample_rate_hz=fs, probe_noise_um_rms=0.05,
                                              initial_speed=tuple(speeds[0]), seed=1))
block = sim.run(len(lp), speeds)                # probes_um (n, 8), shaft (n, 4), keyphasor
d1x = block.probes_um[:, sim.probe_names.index("D1_x")]
for t in range(0, 10, 2):
    s = slice(int(t * fs), int((t + 1) * fs))
    print(f"{lp[s][0]:6.0f}-{lp[s][-1]:6.0f} r/min: D1_x {np.ptp(d1x[s]):6.2f} um pk-pk")
