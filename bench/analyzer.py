"""Throughput of the order tracker: 8 probe channels x 4 orders at 20 kHz.

A 25 s synthetic dual-rotor run-up (LP 500 -> 7000 r/min, HP 1.5 x LP with a
drifting ratio, 1x resonances on both shafts, 2x constant parts, noise) is
tracked offline (whole record) and streaming (default fixed lag; 50 ms
blocks, and 10 ms blocks as a ROS node may deliver them), each timed once
after a warm-up that compiles the numba kernels.  Also prints the worst
amplitude error of the unflagged 1xLP estimates against the closed form, so
a fast-but-wrong tracker shows.  Figures last, one `name: value` per line;
rtf = record duration / wall time on one core.

Node: the analyzer node behind the simulator node in batch mode (the default
run-up at 20 kHz in blocks of 2000, as `rig launch realtime:=false` runs it),
both child processes on a private ROS domain; this process subscribes to
/rig/order_tracks.  analyzer_node_rtf = data time spanned by the estimates /
wall time between the first and the last estimate of the run (the lag-limited
tail that waits for the idle flush is not counted).  It cannot exceed the
simulator's own rate; the analyzer's CPU-only rate (its diagnostics'
processing_rtf) and its dropped-block count are printed above the figures.
"""

from __future__ import annotations

import math
import os
import signal
import subprocess
import tempfile
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np

from rig_nodes import contract
from rig_nodes.analysis import StreamingOrderTracker, track_orders
from rig_nodes.testing import synthetic as sy

FS = 20_000.0
DURATION_S = 25.0
N_CHANNELS = 8
BLOCK_S = 0.05
ORDERS = ("1xLP", "1xHP", "2xLP", "2xHP")
REPO = Path(__file__).resolve().parent.parent
NODE_SIM_SECONDS = 60.0         # the whole default run-up


def run_up(duration_s: float, seed: int = 7):
    t = np.arange(int(round(duration_s * FS))) / FS
    f_lp0, f_lp1 = 500 / 60.0, 7000 / 60.0
    lp = sy.ramp_angle(t, f_lp0, f_lp1, duration_s)
    w_lp = sy.ramp_speed(t, f_lp0, f_lp1, duration_s)
    # HP: ratio drifts 1.6 -> 1.45 (independent schedule), integrated exactly
    ratio0, ratio1 = 1.6, 1.45
    w_hp = w_lp * (ratio0 + (ratio1 - ratio0) * t / duration_s)
    hp = np.concatenate([[0.0], np.cumsum(0.5 * (w_hp[1:] + w_hp[:-1])) / FS])
    rng = np.random.default_rng(seed)
    a_lp = sy.sdof_unbalance_response(w_lp, 2 * math.pi * 3000 / 60, 0.05, 8.0)
    a_hp = sy.sdof_unbalance_response(w_hp, 2 * math.pi * 8000 / 60, 0.08, 4.0)
    sig = np.empty((len(t), N_CHANNELS))
    truth_lp = np.empty((len(t), N_CHANNELS), complex)
    for c in range(N_CHANNELS):
        rot = np.exp(-0.5j * math.pi * (c % 2)) * np.exp(0.3j * c)   # x/y probes, stations
        truth_lp[:, c] = a_lp * rot
        sig[:, c] = (sy.harmonic(lp, 1, truth_lp[:, c]) + sy.harmonic(hp, 1, a_hp * rot)
                     + sy.harmonic(lp, 2, 1.5 * rot) + sy.harmonic(hp, 2, 0.8 * rot)
                     + 0.3 * rng.standard_normal(len(t)))
    return t, sig, {"lp": lp, "hp": hp}, truth_lp


def stream(t, sig, angles, names, block_s=BLOCK_S):
    tracker = StreamingOrderTracker(names, FS, ORDERS, sweep_rate_hz_per_s=2 * 6500 / 60 / 25,
                                    max_order_hz=400.0)
    n = int(round(block_s * FS))
    parts = []
    for i in range(0, len(t), n):
        parts.append(tracker.process(sig[i:i + n], {k: v[i:i + n] for k, v in angles.items()},
                                     float(t[i])))
    parts.append(tracker.flush())
    return parts


def _stamp_of(raw: bytes) -> float:
    """header.stamp of a serialized message, s (int32 sec, uint32 nanosec after the
    4-byte encapsulation)."""
    return int.from_bytes(raw[4:8], "little", signed=True) \
        + 1e-9 * int.from_bytes(raw[8:12], "little")


def node_rtf() -> float:
    from rig_nodes.ros_env import ensure_ros_environment, ros_environment, venv_python
    domain = 60 + os.getpid() % 30
    ensure_ros_environment(domain)
    env = ros_environment(domain)
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.executors import SingleThreadedExecutor
    from rig_interfaces.msg import OrderTrackArray

    logs = Path(tempfile.mkdtemp(prefix="bench_analyzer_"))
    py, config = venv_python(), REPO / "config"

    def start(name, *args):
        with open(logs / f"{name}.log", "wb") as log:
            return subprocess.Popen([py, "-m", f"rig_nodes.nodes.{name}", "--ros-args", *args],
                                    env=env, stdout=log, stderr=subprocess.STDOUT,
                                    process_group=0)

    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain)
    node = rclpy.create_node("bench_analyzer_listener", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    seen: list[tuple[float, float]] = []          # (wall, estimate stamp)
    status: dict[str, str] = {}
    node.create_subscription(OrderTrackArray, contract.rig_name(contract.ORDER_TRACKS),
                             lambda raw: seen.append((time.perf_counter(), _stamp_of(raw))),
                             1000, raw=True)

    def on_diag(msg):
        for st in msg.status:
            if st.name == contract.rig_name(contract.ANALYZER):
                status.clear()
                status.update({kv.key: kv.value for kv in st.values})
    node.create_subscription(DiagnosticArray, contract.DIAGNOSTICS, on_diag, 10)
    procs = []
    try:
        procs.append(start("analyzer", "--params-file", str(config / "analyzer.yaml")))
        deadline = time.monotonic() + 60
        tracks = contract.rig_name(contract.ORDER_TRACKS)
        while node.count_publishers(tracks) == 0 and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.1)
        procs.append(start("simulator", "--params-file", str(config / "simulator.yaml"),
                           "-p", "realtime:=false", "-p", "schedule:=runup",
                           "-p", f"duration_s:={NODE_SIM_SECONDS}", "-p", "min_subscribers:=1"))
        deadline = time.monotonic() + 600
        # the lag holds back at most ~1 s of data until the idle flush
        while (not seen or seen[-1][1] < NODE_SIM_SECONDS - 1.5) \
                and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.1)
        wall_end = time.monotonic() + 3.0             # let the diagnostics catch up
        while time.monotonic() < wall_end:
            executor.spin_once(timeout_sec=0.1)
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGINT)
                try:
                    p.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    os.killpg(p.pid, signal.SIGKILL)
                    p.wait()
        executor.shutdown()
        node.destroy_node()
        context.try_shutdown()
    if len(seen) < 2:
        raise RuntimeError(f"no order tracks from the analyzer; logs in {logs}")
    run = [(w, t) for w, t in seen if t < NODE_SIM_SECONDS - 1.5] or seen
    (w0, t0), (w1, t1) = run[0], run[-1]
    lost = {k: v for k, v in status.items() if k.startswith("lost_blocks")}
    print(f"node: {len(seen)} OrderTrackArray messages (10 per s of data), data "
          f"{t0:.2f}..{t1:.2f} s in "
          f"{w1 - w0:.3f} s wall; analyzer processing_rtf (CPU time in its callbacks) "
          f"{status.get('processing_rtf', '?')}; {lost or 'no diagnostics'}")
    return (t1 - t0) / (w1 - w0)


def main() -> None:
    names = [f"P{c // 2 + 1}_{'xy'[c % 2]}" for c in range(N_CHANNELS)]
    tw, sw, aw, _ = run_up(2.0)          # warm-up: compile and touch every code path
    track_orders(sw, aw, FS, ORDERS, channel_names=names)
    stream(tw, sw, aw, names)

    t, sig, angles, truth_lp = run_up(DURATION_S)
    t0 = time.perf_counter()
    res = track_orders(sig, angles, FS, ORDERS, channel_names=names)
    offline_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    parts = stream(t, sig, angles, names)
    stream_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    stream(t, sig, angles, names, block_s=0.01)
    stream_10ms_s = time.perf_counter() - t0

    idx = np.round(res.times * FS).astype(int)
    est = res.amplitude[:, 0, :]
    tru = truth_lp[idx]
    ok = (res.quality[:, 0, :] == 0) & (np.abs(tru) > 0.2 * np.abs(tru).max())
    err = np.abs(np.abs(est) - np.abs(tru)) / np.abs(tru)
    n_est = sum(len(p) for p in parts)
    print(f"record: {DURATION_S:g} s, {N_CHANNELS} channels x {len(ORDERS)} orders at "
          f"{FS:g} Hz; offline B = {res.bandwidth_hz:.3g} Hz, estimation rate "
          f"{res.fs_estimation_hz:.4g} Hz, {len(res)} offline / {n_est} streaming estimates")
    print(f"wall time: offline {offline_s:.3f} s, streaming {stream_s:.3f} s "
          f"({BLOCK_S * 1000:g} ms blocks), {stream_10ms_s:.3f} s (10 ms blocks)")
    node = node_rtf()
    print(f"analyzer_node_rtf: {node:.1f}")
    print(f"analyzer_offline_1xlp_max_error_pct: {100 * err[ok].max():.3f}")
    print(f"analyzer_stream_rtf_10ms_blocks: {DURATION_S / stream_10ms_s:.1f}")
    print(f"analyzer_stream_rtf: {DURATION_S / stream_s:.1f}")
    print(f"analyzer_offline_rtf: {DURATION_S / offline_s:.1f}")


if __name__ == "__main__":
    main()
