"""Faults injected live: the simulator's set_faults service on a running rig.

A simulator running in real time at LP 3000 / HP 4500 r/min and a recorder (`rig
record`, as a user runs it), each its own process. Through the service this test
adds a coupling misalignment: the first probe block that starts after it carries
the 2xLP line (within one block), /rig/faults (latched) says it acts, and the bag
holds the labels. Bad requests are refused naming the field and the range, the
rig keeps running; clearing leaves no fault.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from rig_nodes.paths import CONFIG_DIR

SIM = "rig_nodes.nodes.simulator"


def test_fault_injected_through_the_service(spawn, rclpy_node, spin_until, tmp_path):
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from rig_interfaces.msg import SampleBlock
    from rig_interfaces.srv import SetFaults
    from std_msgs.msg import String

    from rig_nodes.bag import BagReader
    from rig_nodes.contract import SET_FAULTS_SERVICE
    from rig_nodes.faults.labels import FAULTS_TOPIC, decode_fault_labels
    from rig_nodes.msgs import decode_sample_block

    blocks, labels = [], []
    rclpy_node.create_subscription(
        SampleBlock, "/rig/probes", lambda raw: blocks.append(decode_sample_block(raw)),
        QoSProfile(depth=500, reliability=ReliabilityPolicy.RELIABLE), raw=True)
    rclpy_node.create_subscription(
        String, FAULTS_TOPIC, lambda m: labels.append(json.loads(m.data)),
        QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                   durability=DurabilityPolicy.TRANSIENT_LOCAL))
    rig = Path(sys.executable).parent / "rig"
    bag = tmp_path / "bag"
    recorder = spawn([rig, "record", "-o", bag, "--use-sim-time"], name="rig-record")
    recorder.wait_for_output("ready: recording", stream="stderr")
    spawn.module(SIM, "--ros-args", "--params-file", str(CONFIG_DIR / "simulator.yaml"),
                 "-p", "lp_initial_rpm:=3000.0", "-p", "hp_initial_rpm:=4500.0",
                 "-p", "min_subscribers:=2", name="simulator")
    spin_until(lambda: len(blocks) >= 12 and labels, timeout=120,
               what="12 probe blocks and the first fault labels")
    assert labels[0]["faults"] == []
    client = rclpy_node.create_client(SetFaults, SET_FAULTS_SERVICE)
    spin_until(lambda: client.service_is_ready(), timeout=30, what="the set_faults service")

    def call(action, fault_id="", spec=""):
        future = client.call_async(SetFaults.Request(action=action, id=fault_id, spec=spec))
        spin_until(future.done, timeout=30, what=f"set_faults {action}")
        return future.result()

    for action, fault_id, spec, field, allowed in (
            ("add", "", "coupling_misalignment:parallel_um=9000", "parallel_um", "<= 5000"),
            ("add", "", "rub:at=D9", "at", "allowed: D1"),
            ("add", "", "crak", "kind", "must be one of"),
            ("change", "nothing", "parallel_um=10", "id", "no such fault"),
            ("wipe", "", "", "action", "add, change, clear")):
        refused = call(action, fault_id, spec)
        assert not refused.accepted
        assert field in refused.message and allowed in refused.message, refused.message
    reply = call("add", "mis", "coupling_misalignment:parallel_um=500")
    assert reply.accepted, reply.message
    (fault,) = json.loads(reply.faults)["faults"]
    start = fault["start_s"]
    assert fault["id"] == "mis" and fault["active"] and fault["params"]["parallel_um"] == 500.0
    spin_until(lambda: any(b.t0 >= start for b in blocks), timeout=30,
               what="a probe block after the fault")
    spin_until(lambda: any(f["id"] == "mis" and f["active"] for lab in labels
                           for f in lab["faults"]), timeout=30, what="/rig/faults with it")

    def two_x(block) -> float:
        """D2_x at 2xLP (100 Hz), 0-pk: least squares with 1xLP, 1xHP (75 Hz) and the
        modes' ring-down band, so nothing leaks into it over one 0.1 s block."""
        x = block.data[:, block.channel_names.index("D2_x")]
        t = np.arange(len(x)) * block.sample_period
        freqs = (100.0, 50.0, 75.0, 55.0, 58.0, 62.0, 71.0)
        basis = np.column_stack([np.ones_like(t)] + [f(2 * np.pi * hz * t) for hz in freqs
                                                     for f in (np.cos, np.sin)])
        c = np.linalg.lstsq(basis, x, rcond=None)[0]
        return float(np.hypot(c[1], c[2]))

    # after the start-up transient (the rotor starts at rest at 3000 r/min), before the fault
    before = [two_x(b) for b in blocks if b.t0 >= 0.5 and b.t0 + 0.1 <= start]
    assert before
    after = next(b for b in blocks if b.t0 >= start)
    assert two_x(after) > 20 * max(before), (two_x(after), max(before))
    assert call("clear", "mis").accepted
    spin_until(lambda: labels[-1]["faults"] == [], timeout=30, what="the cleared labels")
    # The recorder on sim time stores a message once later ones have come (its window).
    cleared_at = len(blocks)
    spin_until(lambda: len(blocks) >= cleared_at + 5, timeout=30, what="5 more blocks")
    assert recorder.stop() == 130
    recorded = [decode_fault_labels(m.data) for m in BagReader(bag).messages([FAULTS_TOPIC])]
    assert recorded[0]["faults"] == [] and recorded[-1]["faults"] == []
    assert any(f["id"] == "mis" and f["active"] for lab in recorded for f in lab["faults"])
