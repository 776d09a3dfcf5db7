"""Benchmark of the simulator: core and node, at 20 kHz on the default model.

``.venv/bin/python bench/sim.py`` (``--core``: the core figures only); the core
figures run pinned to one core (the script sets its own affinity).

Core: simulated seconds per wall second of `Simulator.run` in blocks of the
node's default size, during the default run-up (so the gyroscopic re-bases
are included), probes and bearing forces on, with the modal bases of the run-up
already in the cache (a first pass fills it; its time is printed). Goals: lumped
>= 400x real time (sim_core_rtf_20khz), FE >= 200x (sim_core_rtf_20khz_fe).

Faults: the same core run with each fault kind active alone from t = 0 with its
defaults (`sim_core_rtf_20khz_<kind>`, goal >= 50x real time on the lumped model;
`--faults` prints only these).

Node: the simulation node in batch mode (everyone on sim time, flow control by
acknowledgements) publishing the same run-up to a subscriber in another
process, which counts blocks by sequence number. Goal >= 50x real time without
dropped blocks.
"""

import os
import subprocess
import sys
import time
from pathlib import Path

from _util import print_figures

from rig_nodes import contract

REPO = Path(__file__).resolve().parent.parent
SIM_SECONDS = 30.0
TOPICS = contract.BLOCK_TOPICS


def core_rtf(model: str = "lumped", fault: str | None = None, repeat: int = 3) -> float:
    """Sim seconds per wall second of the default run-up, best of `repeat` passes.

    The first pass fills the modal-basis cache (rig_nodes.sim.basis_cache: every lattice
    node the run-up visits, once per config); the timed passes are fresh simulators of
    the same run-up, so they show what a run of an already seen config costs. `fault`:
    that kind active alone from t = 0 with its defaults (the fault integrator,
    rig_nodes/sim/faulted.py).
    """
    import numpy as np

    from rig_nodes.faults import parse_fault
    from rig_nodes.model import default_unbalances, load_rotor_config
    from rig_nodes.model.registry import build_model
    from rig_nodes.schedule import load_schedule
    from rig_nodes.sim import SimConfig, Simulator

    cfg = load_rotor_config()
    system = build_model(model, cfg)
    sched = load_schedule("runup")
    sc = SimConfig()
    n = sc.block_size
    frac = np.arange(n)[:, None] / n
    blocks = int(SIM_SECONDS * sc.sample_rate_hz / n)

    def one_pass() -> tuple[float, Simulator]:
        sim = Simulator(system, default_unbalances(cfg), sc,
                        faults=[parse_fault(fault)] if fault else None)
        t0 = time.perf_counter()
        for _ in range(blocks):
            a = np.array(sched.setpoint(sim.time))
            b = np.array(sched.setpoint(sim.time + n * sc.dt))
            sim.run(n, a + (b - a) * frac)
        return time.perf_counter() - t0, sim

    first, sim = one_pass()
    walls = [one_pass()[0] for _ in range(repeat)]
    wall = min(walls)
    print(f"core {model}{' with ' + fault if fault else ''}: {blocks * n * sc.dt:.1f} s "
          f"simulated in {wall:.3f} s (best of {repeat}; {', '.join(f'{w:.3f}' for w in walls)}; "
          f"first pass {first:.3f} s with {sim.bases.solves} eigen-solves), {sim.rebases} "
          f"rebases per pass")
    return blocks * n * sc.dt / wall


def subscriber(out_path: str) -> None:
    """Child process: count blocks per topic, note sequence gaps and wall-time span."""
    import json

    from rig_nodes.ros_env import ensure_ros_environment
    ensure_ros_environment()
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rig_interfaces.msg import SampleBlock

    from rig_nodes.msgs import decode_sample_block
    rclpy.init()
    node = rclpy.create_node("bench_sim_subscriber")
    qos = QoSProfile(depth=500, reliability=ReliabilityPolicy.RELIABLE)
    state = {t: {"count": 0, "gaps": 0, "next": 0} for t in TOPICS}
    span = {"first": None, "last": None}

    def make(topic):
        def cb(raw):
            seq = decode_sample_block(raw).sequence
            s = state[topic]
            if seq != s["next"]:
                s["gaps"] += seq - s["next"]
            s["next"] = seq + 1
            s["count"] += 1
            span["last"] = time.monotonic()
            if span["first"] is None:
                span["first"] = span["last"]
        return cb

    for t in TOPICS:
        node.create_subscription(SampleBlock, f"/rig/{t}", make(t), qos, raw=True)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    print("ready", flush=True)
    started = time.monotonic()
    while True:
        executor.spin_once(timeout_sec=0.1)
        last = span["last"]
        if last is not None and time.monotonic() - last > 3.0:
            break
        if last is None and time.monotonic() - started > 120:
            break
    executor.shutdown()
    with open(out_path, "w") as f:
        json.dump({"state": state, "wall": (span["last"] or 0) - (span["first"] or 0)}, f)
    node.destroy_node()
    rclpy.shutdown()


def node_rtf() -> tuple[float, int]:
    import json
    import tempfile

    from rig_nodes.ros_env import ros_environment, venv_python
    env = ros_environment(domain_id=90 + os.getpid() % 10)
    out = Path(tempfile.mkdtemp()) / "counts.json"
    py = venv_python()
    sub = subprocess.Popen([py, __file__, "--subscriber", str(out)], env=env,
                           stdout=subprocess.PIPE, text=True)
    try:
        assert sub.stdout.readline().strip() == "ready"
        time.sleep(1.0)                           # discovery
        sim = subprocess.run(
            [py, "-m", "rig_nodes.nodes.simulator", "--ros-args", "--params-file",
             str(REPO / "config" / "simulator.yaml"), "-p", "realtime:=false",
             "-p", f"duration_s:={SIM_SECONDS}", "-p", "schedule:=runup",
             "-p", "probe_noise_um_rms:=0.0", "-p", "min_subscribers:=1"],
            env=env, capture_output=True, text=True, timeout=600)
        if sim.returncode != 0:
            raise RuntimeError(f"simulator failed: {sim.stderr[-2000:]}")
        sub.wait(timeout=60)
    finally:
        if sub.poll() is None:
            sub.kill()
    data = json.loads(out.read_text())
    expected = int(SIM_SECONDS * 20000 / 2000)
    dropped = sum(max(expected - s["count"], 0) + s["gaps"] for s in data["state"].values())
    counts = {t: s["count"] for t, s in data["state"].items()}
    print(f"node: blocks received {counts} of {expected} each, "
          f"{data['wall']:.3f} s from first to last block")
    return SIM_SECONDS / data["wall"], dropped


def fault_figures() -> dict[str, float]:
    """sim_core_rtf_20khz_<kind> for each fault kind active alone (goal >= 50x, lumped)."""
    from rig_nodes.faults import KINDS
    # one core, as the healthy core figures (the child inherits no affinity of main's)
    os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    return {f"sim_core_rtf_20khz_{kind}": core_rtf(fault=kind, repeat=1) for kind in KINDS}


def fault_figures_one_core() -> dict[str, float]:
    """fault_figures() in a child process with BLAS on one thread: the goal is per core."""
    import json
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1",
           "MKL_NUM_THREADS": "1"}
    out = subprocess.run([sys.executable, __file__, "--faults-json"], env=env,
                         capture_output=True, text=True, timeout=1800, check=True)
    print(out.stderr, end="", file=sys.stderr)
    lines = out.stdout.strip().splitlines()
    print("\n".join(lines[:-1]))
    return json.loads(lines[-1])


def main():
    if "--faults-json" in sys.argv[1:]:
        import json
        print(json.dumps(fault_figures()))
        return
    if "--faults" in sys.argv[1:]:             # only the fault figures (no ROS)
        print_figures(fault_figures_one_core())
        return
    # The core figures are per core: this process runs them on one (as `taskset -c 0`
    # would), the node's processes afterwards get every core again.
    allowed = os.sched_getaffinity(0)
    os.sched_setaffinity(0, {min(allowed)})
    try:
        core = core_rtf("lumped")
        core_fe = core_rtf("fe")
    finally:
        os.sched_setaffinity(0, allowed)
    if "--core" in sys.argv:
        print_figures({"sim_core_rtf_20khz": core, "sim_core_rtf_20khz_fe": core_fe})
        return
    faults = fault_figures_one_core()
    node, dropped = node_rtf()
    print_figures({"sim_core_rtf_20khz": core, "sim_core_rtf_20khz_fe": core_fe, **faults,
                   "sim_node_rtf_20khz": node, "sim_node_dropped_blocks": dropped})


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--subscriber":
        subscriber(sys.argv[2])
    else:
        main()
