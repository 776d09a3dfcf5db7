"""`rig simulate` / rig_nodes.run.offline: the bag holds the simulator's samples and the
fault labels; bad input is one line naming the field (exit 2)."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rig_nodes.bag import BagReader
from rig_nodes.errors import RigError
from rig_nodes.faults import FaultSpec, parse_fault
from rig_nodes.faults.labels import FAULTS_TOPIC, decode_fault_labels
from rig_nodes.model.config import load_rotor_config
from rig_nodes.model.registry import build_model
from rig_nodes.model.unbalance import default_unbalances
from rig_nodes.msgs import decode_sample_block
from rig_nodes.run.offline import SimulateRequest, node_sim_params, simulate
from rig_nodes.schedule import load_schedule
from rig_nodes.sim import Simulator, drive, sim_config


def probes(bag: Path) -> np.ndarray:
    blocks = [decode_sample_block(m.data) for m in BagReader(bag).messages(["/rig/probes"])]
    return np.vstack([b.data for b in sorted(blocks, key=lambda b: b.sequence)])


def test_bag_holds_the_simulators_samples_and_the_fault_labels(tmp_path):
    fault = parse_fault("unbalance_change:disc=D1,amount_g_mm=300@0.25")
    result = simulate(SimulateRequest(schedule="runup", duration_s=0.5, seed=3,
                                      faults=[fault], bag_dir=tmp_path / "bag"))
    assert result.sim_time_s == pytest.approx(0.5)
    assert result.faults == [fault.to_dict()]
    # The same simulator by hand: the same parameters file, schedule and block cut.
    cfg = sim_config(node_sim_params({"seed": 3}))
    rotor = load_rotor_config()
    sim = Simulator(build_model("lumped", rotor), default_unbalances(rotor), cfg,
                    faults=[fault])
    schedule = load_schedule("runup")
    want = np.vstack([sim.run(cfg.block_size, drive.block_setpoints(
        schedule, sim.time, cfg.block_size, cfg.dt)).probes_um for _ in range(5)])
    # the node's precision: probes travel as float32 (rig_nodes.sim.BLOCK_PRECISION)
    assert np.array_equal(probes(result.bag), want.astype(np.float32).astype(float))
    labels = [decode_fault_labels(m.data) for m in BagReader(result.bag).messages([FAULTS_TOPIC])]
    assert [lab["t"] for lab in labels] == [0.0, pytest.approx(0.3)]
    assert [lab["faults"][0]["active"] for lab in labels] == [False, True]
    assert labels[1]["faults"][0]["params"]["amount_g_mm"] == 300.0


@pytest.mark.parametrize("request_kw, field", [
    ({"duration_s": -1.0}, "duration"),
    ({"duration_s": float("nan")}, "duration"),
    ({"seed": -4}, "seed"),
    ({"model": "beam"}, "model"),
    ({"schedule": "no_such_schedule"}, "schedule name"),
    ({"faults": [FaultSpec("crackk", {})]}, "kind"),
    ({"faults": [FaultSpec("rub", {"clearance_um": 0.0})]}, "clearance_um"),
    ({"faults": [FaultSpec("rub", {"at": "D9"})]}, "at"),
    ({"faults": [FaultSpec("rub", {}, start_s=2.0, end_s=1.0)]}, "end_s"),
])
def test_bad_requests_name_the_field(tmp_path, request_kw, field):
    with pytest.raises(RigError, match=field):
        simulate(SimulateRequest(duration_s=request_kw.pop("duration_s", 0.2),
                                 bag_dir=tmp_path / "bag", **request_kw))
    assert not (tmp_path / "bag").exists()


def test_cli_json_and_bad_input(tmp_path):
    rig = [str(Path(sys.executable).parent / "rig")]
    ok = subprocess.run(rig + ["simulate", "--duration", "0.2", "--fault",
                               "coupling_misalignment:parallel_um=100", "--bag",
                               str(tmp_path / "a"), "--json"],
                        capture_output=True, text=True, timeout=300)
    assert ok.returncode == 0, ok.stderr
    out = json.loads(ok.stdout)
    assert set(out) == {"bag", "sim_time_s", "wall_time_s", "faults"}
    assert out["faults"][0]["kind"] == "coupling_misalignment"
    assert out["faults"][0]["params"]["parallel_um"] == 100.0
    for args, field in ((["--fault", "rub:clearance_um=abc"], "clearance_um"),
                        (["--fault", "rub:friction=2"], "friction"),
                        (["--fault", "looseness"], "kind"),
                        (["--duration", "inf"], "duration"),
                        (["--bag", str(tmp_path / "a")], "exists")):
        argv = rig + ["simulate", "--duration", "0.2", "--bag", str(tmp_path / "b")] + args
        bad = subprocess.run(argv, capture_output=True, text=True, timeout=300)
        assert bad.returncode == 2, (args, bad.stderr)
        assert field in bad.stderr and "Traceback" not in bad.stderr, bad.stderr
        assert len(bad.stderr.strip().splitlines()) == 1, bad.stderr
