"""`rig campaign` on an embedded 2-worker LocalCluster, as its own process: every case a row,
the model's numbers those of an independent route, a failing case recorded, and the same
dataset on 1 worker as on 2."""

import json
import math

import numpy as np
import pytest
from campaign_files import (
    B4,
    b4_cases,
    read_rows,
    result_json,
    results_only,
    rig_campaign,
    write,
)

from rig_nodes.model import RAD_S_PER_RPM, campbell, load_rotor_config
from rig_nodes.model.config import write_with_values
from rig_nodes.model.registry import build_model
from rig_nodes.paths import DEFAULT_ROTOR_CONFIG


@pytest.fixture(scope="module")
def two_workers(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("campaign2")
    path = write(tmp, b4_cases())
    proc = rig_campaign(tmp, path, "--workers", 2, "--out", tmp / "out", "--json")
    return tmp, proc


def first_two_forward_1xlp(config_file):
    system = build_model("lumped", load_rotor_config(config_file))
    c = campbell(system, np.linspace(0, 8000, 120) * RAD_S_PER_RPM)
    return [x.lp_rpm for x in c.critical("LP", "forward")][:2]


def test_every_case_is_a_row_and_the_failing_one_says_why(two_workers):
    tmp, proc = two_workers
    assert proc.returncode == 1, proc.stderr          # one case failed
    data = result_json(proc)
    assert data["cases"] == 5 and data["succeeded"] == 4 and data["failed"] == 1
    assert data["engine"] == "dask" and data["workers"] == 2 and data["wall_time_s"] > 0
    rows = read_rows(tmp / "out")
    assert [r["case"] for r in rows] == [0, 1, 2, 3, 4]
    assert data["dataset"] == str(tmp / "out" / "dataset.parquet")
    failed = rows[4]
    assert failed["status"] == "failed" and "lowest natural frequency" in failed["error"]
    assert all(r["status"] == "succeeded" and r["error"] == "" for r in rows[:4])
    # the progress line on stderr counted every case and the failure
    assert "5/5 done, 1 failed" in proc.stderr
    # parameters as columns
    assert rows[3]["param.inter_shaft_bearing.B4.ky"] == 1e8
    assert math.isnan(rows[0]["param.inter_shaft_bearing.B4.ky"])   # default case sets none


def test_default_case_is_table_1_and_b4_cases_match_an_edited_config_file(two_workers, tmp_path):
    tmp, _ = two_workers
    rows = read_rows(tmp / "out")
    assert [round(rows[0]["crit_1xLP_1_rpm"]), round(rows[0]["crit_1xLP_2_rpm"])] == [3528, 4524]
    assert rows[0]["crit_1xLP_1_mode"] == "LPT bending + HP translation"
    for row in rows[1:4]:
        k = row["param.inter_shaft_bearing.B4.ky"]
        edited = tmp_path / f"rotor_{k:.0e}.yaml"      # the route of a user editing the file
        write_with_values(DEFAULT_ROTOR_CONFIG, edited, {
            tuple(B4[0].split(".")) + ("value",): k, tuple(B4[1].split(".")) + ("value",): k})
        expected = first_two_forward_1xlp(edited)
        assert row["crit_1xLP_1_rpm"] == pytest.approx(expected[0], rel=1e-9)
        assert row["crit_1xLP_2_rpm"] == pytest.approx(expected[1], rel=1e-9)
    # a stiffer inter-shaft bearing raises the first critical (issue 14: +3.2 % at 1e8 N/m)
    first = [r["crit_1xLP_1_rpm"] for r in rows[1:4]]
    assert first[0] < rows[0]["crit_1xLP_1_rpm"] < first[1] < first[2]
    assert first[2] / rows[0]["crit_1xLP_1_rpm"] - 1 == pytest.approx(0.032, abs=0.002)


def test_summary_and_manifest_are_written(two_workers):
    tmp, _ = two_workers
    summary = (tmp / "out" / "summary.md").read_text()
    assert "## Labels and features" in summary and "## Failed cases" in summary
    assert "sagging" in summary
    manifest = json.loads((tmp / "out" / "campaign.json").read_text())
    assert manifest["cases"] == 5 and manifest["kind"] == "model"


def test_one_worker_gives_the_same_dataset_as_two(two_workers):
    tmp, _ = two_workers
    proc = rig_campaign(tmp, tmp / "campaign.yaml", "--workers", 1, "--out", tmp / "one",
                        "--json")
    data = result_json(proc)
    assert data["workers"] == 1 and data["succeeded"] == 4
    assert results_only(read_rows(tmp / "one")) == results_only(read_rows(tmp / "out"))


def test_an_output_folder_of_another_campaign_or_other_files_is_refused(two_workers,
                                                                       tmp_path):
    tmp, _ = two_workers
    other = write(tmp_path, {**b4_cases(failing=False), "name": "other"})
    proc = rig_campaign(tmp_path, other, "--out", tmp / "out")
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1, proc.stderr
    assert "holds the results of campaign 'b4_small', not 'other'" in proc.stderr
    (tmp_path / "busy").mkdir()
    (tmp_path / "busy" / "notes.txt").write_text("mine")
    proc = rig_campaign(tmp_path, other, "--out", tmp_path / "busy")
    assert proc.returncode == 2 and "other files" in proc.stderr
    assert (tmp_path / "busy" / "notes.txt").read_text() == "mine"


@pytest.mark.parametrize("argv, words", [
    (["--workers", "0"], ["--workers = 0", ">= 1"]),
    (["--workers", "1e6"], ["--workers", "<= 256"]),
    (["--scheduler", "localhost"], ["--scheduler = 'localhost'", "tcp://HOST:8786"]),
])
def test_bad_options_are_one_line(tmp_path, argv, words):
    path = write(tmp_path, b4_cases(failing=False))
    proc = rig_campaign(tmp_path, path, *argv)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1, proc.stderr
    for w in words:
        assert w in proc.stderr
