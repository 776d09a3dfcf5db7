"""Recorder throughput: SampleBlock-sized messages as fast as the recorder takes them.

A publisher process sends probe blocks (200 samples x 8 channels float64,
~13 kB of CDR) to a recorder process for ~10 s. It keeps at most `WINDOW`
blocks ahead of what the recorder reports on /diagnostics, so the rate is
the recorder's, not the publisher's. The recorder's bag then tells how many
blocks arrived and over how long (receive times), independently of the
reports. First, in-process, the bag writer alone per chunk compression on
the same blocks (payload MB/s and size ratio), which is why the recorder
default is no compression.

Figures last, one ``name: value`` each:

* ``writer_<compression>_mb_per_s`` / ``writer_<compression>_size_ratio``
* ``bag_to_rrd_rtf`` -- seconds of sim time per wall second that ``rig view``
  (`export_bag`: decoding, offline order tracking, Campbell and mode panels,
  writing the .rrd) converts, on a 60 s default run-up bag written from the
  simulation core without a ROS graph (rig_nodes.testing.sim_bag)
* ``recorder_rtf_20khz`` -- real-time factor the recorder sustains for one
  20 kHz probe topic in 200-sample blocks (blocks/s x 200 / 20000)
* ``recorder_blocks_per_s``, ``recorder_mb_per_s``, ``recorder_dropped_blocks``

Usage: ``.venv/bin/python bench/record.py [--seconds 10]``
"""

from __future__ import annotations

import argparse
import os
import random
import shutil
import signal
import subprocess
import tempfile
import time
from pathlib import Path

from _util import print_figures

from rig_nodes import contract

TOPIC = "/bench/blocks"
N_SAMPLES, N_CHANNELS = 200, 8
FS = 20_000.0
WINDOW = 4000                 # blocks in flight at most (below the recorder's queue depth)
DIAGNOSTICS_PERIOD = 0.05     # s; with WINDOW, allows up to 80k blocks/s


def probe_block_bytes(sequence: int = 0) -> bytes:
    """One serialized SampleBlock as the simulator sends it (sine + noise, um)."""
    import array

    import numpy as np
    from rclpy.serialization import serialize_message
    from rig_interfaces.msg import SampleBlock
    rng = np.random.default_rng(sequence)
    t = (np.arange(N_SAMPLES) + sequence * N_SAMPLES) / FS
    x = (30.0 * np.cos(2 * np.pi * 120.0 * t[:, None] + np.arange(N_CHANNELS))
         + 0.5 * rng.standard_normal((N_SAMPLES, N_CHANNELS)))
    msg = SampleBlock(sequence=sequence, sample_period=1 / FS, n_samples=N_SAMPLES,
                      channel_names=[f"P{k // 2}_{'xy'[k % 2]}" for k in range(N_CHANNELS)],
                      units=["um"] * N_CHANNELS)
    msg.data = array.array("d", x.tobytes())
    return serialize_message(msg)


def sequence_offset(template: bytes) -> int:
    """Byte offset of SampleBlock.sequence in the CDR, found by serializing two values."""
    from rclpy.serialization import deserialize_message, serialize_message
    from rig_interfaces.msg import SampleBlock
    msg = deserialize_message(template, SampleBlock)
    msg.sequence = 0x0102030405060708
    marked = serialize_message(msg)
    return marked.index((0x0102030405060708).to_bytes(8, "little"))


# -- writer alone -------------------------------------------------------------------------

def writer_figures(blocks: list[bytes], seconds: float) -> dict:
    from rig_nodes.bag import BagWriter, WriterOptions
    figures = {}
    for compression in ("none", "lz4", "zstd"):
        with tempfile.TemporaryDirectory() as tmp:
            bag = BagWriter(Path(tmp) / "w", WriterOptions(compression=compression))
            topic = bag.add_topic(TOPIC, "rig_interfaces/msg/SampleBlock")
            n, t0 = 0, time.perf_counter()
            while time.perf_counter() - t0 < seconds:
                for data in blocks:
                    bag.write(topic, data, n)
                    n += 1
            bag.close()
            elapsed = time.perf_counter() - t0
            size = (Path(tmp) / "w" / "w_0.mcap").stat().st_size
        payload = n * len(blocks[0])
        figures[f"writer_{compression}_mb_per_s"] = payload / elapsed / 1e6
        figures[f"writer_{compression}_size_ratio"] = size / payload
    return figures


# -- publisher process --------------------------------------------------------------------

def publish(seconds: float) -> None:
    """Child: publish blocks for `seconds`, never more than WINDOW ahead of the recorder."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rig_interfaces.msg import SampleBlock

    rclpy.init()
    node = rclpy.create_node("bench_block_publisher")
    publisher = node.create_publisher(
        SampleBlock, TOPIC, QoSProfile(depth=WINDOW + 500, reliability=ReliabilityPolicy.RELIABLE))
    recorded = [0]

    def on_diagnostics(msg):
        for status in msg.status:
            for kv in status.values:
                if kv.key == f"count {TOPIC}":
                    recorded[0] = int(kv.value)
    node.create_subscription(DiagnosticArray, contract.DIAGNOSTICS, on_diagnostics, 10)
    template = bytearray(probe_block_bytes())
    at = sequence_offset(bytes(template))
    while publisher.get_subscription_count() == 0:
        rclpy.spin_once(node, timeout_sec=0.05)
    sent, t0 = 0, time.monotonic()
    while time.monotonic() - t0 < seconds:
        if sent - recorded[0] >= WINDOW:
            rclpy.spin_once(node, timeout_sec=0.01)   # let the recorder catch up
            continue
        template[at:at + 8] = sent.to_bytes(8, "little")
        publisher.publish(bytes(template))
        sent += 1
        if sent % 200 == 0:
            rclpy.spin_once(node, timeout_sec=0)
    publisher.wait_for_all_acked(rclpy.duration.Duration(seconds=5))
    print(f"PUBLISHED {sent}", flush=True)


# -- orchestration --------------------------------------------------------------------------

def start(argv: list[str], env: dict, log: Path) -> subprocess.Popen:
    with open(log, "wb") as out:
        return subprocess.Popen(argv, env=env, stdout=out, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, process_group=0)


def stop(process: subprocess.Popen, timeout: float = 20.0) -> int:
    if process.poll() is None:
        os.killpg(process.pid, signal.SIGINT)
        try:
            return process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
    return process.wait()


def recorder_figures(seconds: float, work: Path) -> tuple[dict, Path]:
    from rig_nodes.bag import BagReader
    from rig_nodes.ros_env import ros_environment, venv_python
    env = ros_environment(random.randint(1, 100))
    bag = work / "bench_bag"
    python = venv_python()
    recorder = start([python, "-m", "rig_nodes.nodes.recorder", "--ros-args",
                      "-p", f"output:={bag}", "-p", f"topics:=[{TOPIC}]",
                      "-p", f"diagnostics_period:={DIAGNOSTICS_PERIOD}",
                      "-p", f"queue_depth:={WINDOW + 500}"], env, work / "recorder.log")
    publisher = None
    try:
        publisher = start([python, __file__, "--publisher", "--seconds", str(seconds)], env,
                          work / "publisher.log")
        publisher.wait(timeout=seconds + 120)
        time.sleep(1.0)   # the last blocks reach the bag
    finally:
        if publisher is not None:
            stop(publisher)
        code = stop(recorder)
    log = (work / "publisher.log").read_text()
    if code != 0 or "PUBLISHED" not in log:
        raise SystemExit(f"benchmark failed (recorder exit {code}):\n{log}\n"
                         f"{(work / 'recorder.log').read_text()}")
    published = int(log.split("PUBLISHED")[1].split()[0])
    with BagReader(bag) as reader:
        times, size = [], 0
        for message in reader.messages([TOPIC]):
            times.append(message.log_time_ns)
            size += len(message.data)
    span = (times[-1] - times[0]) / 1e9
    blocks_per_s = (len(times) - 1) / span
    return {
        "recorder_rtf_20khz": blocks_per_s * N_SAMPLES / FS,
        "recorder_blocks_per_s": blocks_per_s,
        "recorder_mb_per_s": size * (len(times) - 1) / len(times) / span / 1e6,
        "recorder_dropped_blocks": published - len(times),
    }, bag


def bag_to_rrd_rtf(bag: Path) -> float | None:
    """Figure ``bag_to_rrd_rtf``: seconds of recorded sim time that ``rig view`` turns into
    an .rrd per wall second, for the default run-up bag.

    The bag is the simulation core with config/simulator.yaml following schedule
    'runup' (60 s), written beside ``bag`` by rig_nodes.testing.sim_bag: the messages the
    simulation node publishes, with no ROS graph, so the figure is the conversion's
    alone and the same bag every run. The time is that of `export_bag` -- what
    ``rig view`` runs: decoding, offline order tracking, Campbell and mode panels,
    writing the .rrd.
    """
    from rig_nodes.model.config import load_rotor_config
    from rig_nodes.model.registry import build_model
    from rig_nodes.model.unbalance import default_unbalances
    from rig_nodes.paths import CONFIG_DIR
    from rig_nodes.schedule import load_schedule
    from rig_nodes.sim.config import PARAMS as SIM_PARAMS
    from rig_nodes.testing.sim_bag import write_simulated_bag
    from rig_nodes.validation import load_yaml
    from rig_nodes.viz import export_bag
    node_params = load_yaml(CONFIG_DIR / "simulator.yaml")["/**"]["ros__parameters"]
    cfg = load_rotor_config(None)
    system = build_model(node_params.get("model", "lumped"), cfg)
    schedule = load_schedule("runup")
    runup = bag.parent / "runup_bag"
    write_simulated_bag(runup, system, default_unbalances(cfg), schedule.duration,
                        sim_params={k: v for k, v in node_params.items() if k in SIM_PARAMS},
                        setpoint=schedule.setpoint)
    summary = export_bag(runup, runup / "runup.rrd", system=system)
    size_mb = summary.output.stat().st_size / 1e6
    print(f"bag -> rrd: {summary.sim_seconds:.1f} s of sim time in {summary.wall_seconds:.2f} s, "
          f"{size_mb:.0f} MB .rrd, order tracks {summary.orders_source}", flush=True)
    return summary.realtime_factor


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="publishing time")
    parser.add_argument("--publisher", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    from rig_nodes.ros_env import ensure_ros_environment
    ensure_ros_environment()
    if args.publisher:
        publish(args.seconds)
        return
    # Distinct blocks, more than a 1 MiB chunk holds: a compressor must not find repeats
    # that real data would not have.
    blocks = [probe_block_bytes(i) for i in range(200)]
    figures = writer_figures(blocks, seconds=2.0)
    work = Path(tempfile.mkdtemp(prefix="rig-bench-record-"))
    try:
        recorded, bag = recorder_figures(args.seconds, work)
        rtf = bag_to_rrd_rtf(bag)
        if rtf is not None:
            figures["bag_to_rrd_rtf"] = rtf
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print(f"probe block: {len(blocks[0])} bytes of CDR ({N_SAMPLES} samples x {N_CHANNELS} "
          f"channels float64)")
    print_figures({**figures, **recorded})


if __name__ == "__main__":
    main()
