"""Run cases (time domain: rig simulate + the offline analyzer) on a 2-worker LocalCluster:
the measured critical speed is the model's, the 1x response is linear in the unbalance, a
misaligned coupling shows its 2x, the rows carry the fault labels, kept bags go to `rig
compare`, and a case gives the same row on a worker as in this process."""

import json
import math
import subprocess
from pathlib import Path

import numpy as np
import pytest
from campaign_files import (
    RIG,
    read_rows,
    result_json,
    results_only,
    rig_campaign,
    write,
)

from rig_nodes.campaign.cases import run_case
from rig_nodes.campaign.engine import make_tasks
from rig_nodes.campaign.spec import load_campaign
from rig_nodes.campaign.store import _jsonable
from rig_nodes.model import (
    RAD_S_PER_RPM,
    build_lumped,
    default_unbalances,
    load_rotor_config,
    unbalance_response,
)

RAMP = """description: LP 3000 -> 4000 r/min at 100 r/min/s through the first critical
lp:
  start: 3000
  segments:
    - {kind: hold, duration: 2}
    - {kind: ramp, to: 4000, rate: 100}
hp:
  ratio: 1.5
"""
DWELL = """description: LP 3000 r/min held 6 s
lp:
  start: 3000
  segments:
    - {kind: hold, duration: 6}
hp:
  ratio: 1.5
"""


@pytest.fixture(scope="module")
def campaign_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("runcases")
    (tmp / "ramp.yaml").write_text(RAMP)
    (tmp / "dwell.yaml").write_text(DWELL)
    data = {"name": "run_small", "kind": "run", "seed": 5,
            "base": {"schedule": "ramp.yaml", "keep_bags": True,
                     "orders": ["1xLP", "1xHP", "2xLP"]},
            "design": {"cases": [
                {"name": "ramp", "set": {"unbalance[0].amount": 1e-4}},
                {"name": "ramp, LP unbalance x2", "set": {"unbalance[0].amount": 2e-4}},
                {"name": "dwell healthy", "schedule": "dwell.yaml"},
                {"name": "dwell misaligned", "schedule": "dwell.yaml",
                 "faults": [{"kind": "coupling_misalignment", "parallel_um": 300}],
                 "labels": {"severity": "medium"}}]}}
    path = write(tmp, data)
    proc = rig_campaign(tmp, path, "--workers", 2, "--out", tmp / "out", "--json")
    return tmp, path, proc


def level(row, order):
    return max(x for k, x in row.items() if k.startswith(f"level_{order}_")
               and k.endswith("_um_0pk") and not math.isnan(x))


def test_every_run_case_succeeds_with_its_labels(campaign_run):
    tmp, _, proc = campaign_run
    assert proc.returncode == 0, proc.stderr
    data = result_json(proc)
    assert data["cases"] == data["succeeded"] == 4 and data["workers"] == 2
    rows = read_rows(tmp / "out")
    assert [r["fault_kind"] for r in rows] == ["healthy"] * 3 + ["coupling_misalignment"]
    assert rows[3]["fault.coupling_misalignment.parallel_um"] == 300.0
    assert rows[3]["label.severity"] == "medium" and rows[3]["sim_time_s"] > 6.0
    summary = (tmp / "out" / "summary.md").read_text()
    assert "coupling_misalignment" in summary and "## Labels and features" in summary


def test_measured_critical_speed_is_the_models_and_1x_is_linear_in_the_unbalance(campaign_run):
    tmp, _, _ = campaign_run
    ramp, double = read_rows(tmp / "out")[:2]
    # the model's steady-state 1xLP response at the probe that saw the critical speed
    cfg = load_rotor_config()
    lp = np.linspace(3000, 4000, 2001)
    resp = unbalance_response(build_lumped(cfg), default_unbalances(cfg), lp * RAD_S_PER_RPM)
    z = np.abs(resp.probes("1xLP")[:, resp.probe_names().index(ramp["measured_1xLP_1_probe"])])
    steady_peak = lp[np.argmax(z)]
    assert abs(steady_peak - 3528) < 30              # the first critical, seen at that probe
    # a resonance crossed at 100 r/min/s peaks late, by 0.2-0.8 % (bag_analysis.py)
    late = ramp["measured_1xLP_1_rpm"] / steady_peak - 1
    assert 0.001 < late < 0.01, late
    assert double["measured_1xLP_1_rpm"] == pytest.approx(ramp["measured_1xLP_1_rpm"],
                                                          rel=2e-3)
    for probe in ("D1_x", "D2_x", "D3_x", "D4_y"):
        ratio = double[f"peak_1xLP_{probe}_um_0pk"] / ramp[f"peak_1xLP_{probe}_um_0pk"]
        assert ratio == pytest.approx(2.0, rel=0.03), probe
    # the HP unbalance did not change: nor does the 1xHP response
    assert double["peak_1xHP_D4_x_um_0pk"] == pytest.approx(ramp["peak_1xHP_D4_x_um_0pk"],
                                                            rel=0.03)


def test_misalignment_shows_its_2x(campaign_run):
    tmp, _, _ = campaign_run
    healthy, misaligned = read_rows(tmp / "out")[2:]
    assert level(misaligned, "2xLP") >= 10 * level(healthy, "2xLP")
    assert level(misaligned, "1xLP") == pytest.approx(level(healthy, "1xLP"), rel=0.05)


def test_a_case_on_a_worker_is_the_case_here(campaign_run):
    tmp, path, _ = campaign_run
    rows = read_rows(tmp / "out")
    campaign = load_campaign(path)
    (task,) = make_tasks(campaign, tmp / "here", {3})
    task["keep_bag"] = False
    here = _jsonable(run_case(task, campaign.base.rotor_raw))
    assert results_only([here]) == results_only([rows[3]])


def test_compare_overlays_kept_bags_of_campaign_cases(campaign_run):
    tmp, _, _ = campaign_run
    rows = read_rows(tmp / "out")
    assert all(Path(r["bag"]).is_dir() for r in rows)
    out = tmp / "compare"
    proc = subprocess.run([RIG, "compare", f"{tmp / 'out'}#0", f"{tmp / 'out'}#1",
                           "--probe", "D2_x", "--out", str(out), "--json"], cwd=tmp,
                          capture_output=True, text=True, timeout=600, check=False)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    lp = {c["input"]: c["rpm"] for c in data["critical_speeds"] if c["order"] == "1xLP"}
    assert len(lp) == 2 and np.ptp(list(lp.values())) < 0.003 * max(lp.values())
    peaks = [p["peak_um_0pk"] for p in data["peaks"] if p["order"] == "1xLP"]
    assert peaks[1] / peaks[0] == pytest.approx(2.0, rel=0.03)
    assert all((out / f"{k}.png").stat().st_size > 10_000 for k in ("bode_1xLP", "polar_1xLP"))

