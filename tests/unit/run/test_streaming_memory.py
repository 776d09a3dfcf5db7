"""The streaming data path holds a bounded amount of memory: a 10-minute run allocates
no more at its peak than a 1-minute one.

The path of a batch run without ROS: the simulator block by block, each block
serialized and written to an MCAP bag (testing.sim_bag, the messages the node
publishes), and the streaming order tracker fed the same blocks (the analyzer
node's core). Measured by allocation tracking (tracemalloc's peak of live Python
and numpy allocations), not by time. The rig goes up and down the same speed range
in 1-minute cycles, so both runs see the same speeds (the modal-basis cache is
filled after the first cycle) and only the duration differs. 2 kHz sampling keeps
the 10 minutes short; the code paths are those of 20 kHz.

What may grow, and why the bound allows 5 % or 256 kB: the MCAP writer keeps one
index record per chunk for the file's summary (tens of bytes per chunk, ~100 kB
for this 10-minute bag), and the basis cache its bounded table (basis_cache.MEMORY_BYTES).
"""

import tracemalloc

import numpy as np
import pytest

from rig_nodes.analysis import StreamingOrderTracker
from rig_nodes.model import (
    RAD_S_PER_RPM,
    build_lumped,
    default_unbalances,
    load_rotor_config,
)
from rig_nodes.sim import Simulator, sim_config
from rig_nodes.testing.sim_bag import write_simulated_bag

FS = 2000.0
PARAMS = {"sample_rate_hz": FS, "block_size": 1000, "probe_noise_um_rms": 0.05}
CYCLE_S = 60.0


def triangle(t: float) -> tuple[float, float]:
    """LP 300 -> 6000 -> 300 r/min per minute, HP 1.5 x LP (rad/s)."""
    phase = (t % CYCLE_S) / CYCLE_S
    lp = (300.0 + 5700.0 * (1 - abs(2 * phase - 1))) * RAD_S_PER_RPM
    return lp, 1.5 * lp


@pytest.fixture(scope="module")
def rotor():
    cfg = load_rotor_config()
    return build_lumped(cfg), default_unbalances(cfg)


def peak_bytes(fn) -> int:
    tracemalloc.start()
    try:
        tracemalloc.reset_peak()
        base = tracemalloc.get_traced_memory()[0]
        fn()
        return tracemalloc.get_traced_memory()[1] - base
    finally:
        tracemalloc.stop()


def simulate_and_record(rotor, tmp_path, minutes: float):
    system, unbalances = rotor
    bag = tmp_path / f"bag{minutes:g}_{len(list(tmp_path.iterdir()))}"
    return lambda: write_simulated_bag(bag, system, unbalances, 60.0 * minutes,
                                       sim_params=PARAMS, setpoint=triangle)


def simulate_and_track(rotor, minutes: float):
    system, unbalances = rotor

    def run():
        sim = Simulator(system, unbalances, sim_config(PARAMS))
        tracker = StreamingOrderTracker(sim.probe_names, FS)
        n = sim.config.block_size
        estimates = 0
        for _ in range(round(60.0 * minutes * FS / n)):
            sim.set_setpoint(*triangle(sim.time + 0.5 * n * sim.dt))
            b = sim.run(n)
            out = tracker.process(b.probes_um, {"lp": b.shaft[:, 0], "hp": b.shaft[:, 2]},
                                  b.t0)
            estimates += len(out)
        assert estimates > 0
    return run


def test_recording_a_10_minute_run_peaks_no_higher_than_a_1_minute_one(rotor, tmp_path):
    simulate_and_record(rotor, tmp_path, 1.0)()              # fill caches, compile
    one = peak_bytes(simulate_and_record(rotor, tmp_path, 1.0))
    ten = peak_bytes(simulate_and_record(rotor, tmp_path, 10.0))
    assert len(list(tmp_path.glob("bag10_*/*.mcap"))) == 1
    # equal up to allocator noise: 5 % or 256 kB
    print(f"peak: 1 minute {one} B, 10 minutes {ten} B")
    assert ten <= 1.05 * one + 256_000, (one, ten)


def test_tracking_a_10_minute_run_peaks_no_higher_than_a_1_minute_one(rotor):
    simulate_and_track(rotor, 1.0)()
    one = peak_bytes(simulate_and_track(rotor, 1.0))
    ten = peak_bytes(simulate_and_track(rotor, 10.0))
    print(f"peak: 1 minute {one} B, 10 minutes {ten} B")
    assert ten <= 1.05 * one + 256_000, (one, ten)
    # and the check can fail: a path that kept every block would show it
    kept: list[np.ndarray] = []

    def hoarding():
        simulate_and_track(rotor, 0.2)()
        kept.extend(np.zeros(20000) for _ in range(50))    # 8 MB kept alive
    assert peak_bytes(hoarding) > one + 4_000_000
