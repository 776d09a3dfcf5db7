"""`rig simulate` gives the samples of `rig run` (same config, schedule, seed, faults):
the same simulator and block cut, without ROS; and its bag carries the same topics'
samples byte for byte (probe noise on: config/simulator.yaml, seed 7) and the same
fault labels. Faults from both ways of giving them: --fault, and the schedule's
faults: list."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from rig_nodes.bag import BagReader
from rig_nodes.faults.labels import FAULTS_TOPIC, decode_fault_labels
from rig_nodes.msgs import decode_sample_block

SCHEDULE = """name: short_dwell
lp: {start: 2000, segments: [{kind: hold, duration: 0.5}, {kind: ramp, to: 2600, rate: 400}]}
hp: {ratio: 1.5}
faults:
  - {kind: unbalance_change, start_s: 1.55, disc: D1, amount_g_mm: 300}
"""
FAULT = "coupling_misalignment:parallel_um=300@1.0-2.5"


def samples(bag: Path, topic: str) -> tuple[np.ndarray, list[bytes]]:
    raws = [m.data for m in BagReader(bag).messages([topic])]
    blocks = sorted((decode_sample_block(r) for r in raws), key=lambda b: b.sequence)
    return np.vstack([b.data for b in blocks]), sorted(raws)


def test_simulate_and_run_give_the_same_samples(ros_domain_id, tmp_path):
    schedule = tmp_path / "short_dwell.yaml"
    schedule.write_text(SCHEDULE)
    rig = Path(sys.executable).parent / "rig"
    run = subprocess.run(
        [str(rig), "run", "--schedule", str(schedule), "--seed", "7", "--json", "--fault", FAULT,
         "--domain-id", str(ros_domain_id), "--output", str(tmp_path / "report"),
         "--bag", str(tmp_path / "live")], capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-4000:]
    sim = subprocess.run(
        [str(rig), "simulate", "--schedule", str(schedule), "--seed", "7", "--json",
         "--fault", FAULT, "--bag", str(tmp_path / "offline")], capture_output=True, text=True, timeout=600)
    assert sim.returncode == 0, sim.stderr[-4000:]
    result = json.loads(sim.stdout)
    assert set(result) == {"bag", "sim_time_s", "wall_time_s", "faults"}
    assert result["sim_time_s"] == 3.0
    assert [f["kind"] for f in result["faults"]] == ["unbalance_change", "coupling_misalignment"]
    for topic in ("/rig/probes", "/rig/bearing_forces", "/rig/shaft_block"):
        live, live_raw = samples(tmp_path / "live", topic)
        offline, offline_raw = samples(tmp_path / "offline", topic)
        assert live.shape == offline.shape == (60000, live.shape[1]), topic
        assert np.array_equal(live, offline), topic
        assert live_raw == offline_raw, topic         # the same messages, byte for byte
    assert np.std(samples(tmp_path / "offline", "/rig/probes")[0][:, 0]) > 0.0
    labels = {name: [decode_fault_labels(m.data) for m in
                     BagReader(tmp_path / name).messages([FAULTS_TOPIC])]
              for name in ("live", "offline")}
    assert labels["live"] == labels["offline"]
    active = [[f["id"] for f in lab["faults"] if f["active"]] for lab in labels["offline"]]
    assert active == [[], ["coupling_misalignment"],
                      ["unbalance_change", "coupling_misalignment"], ["unbalance_change"]]
