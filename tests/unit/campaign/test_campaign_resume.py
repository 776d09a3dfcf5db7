"""A campaign killed mid-way (SIGKILL of `rig campaign` and its LocalCluster) loses no finished
case: --resume keeps every case the journal holds, byte for byte, and runs only the others."""

import json
import os
import signal
import subprocess
import time

from campaign_files import (
    RIG,
    b4_grid,
    read_rows,
    result_json,
    results_only,
    rig_campaign,
    write,
)

from rig_nodes.campaign.cases import run_case
from rig_nodes.campaign.engine import make_tasks
from rig_nodes.campaign.spec import load_campaign
from rig_nodes.campaign.store import JOURNAL, _jsonable

CASES = 12


def journal_rows(path):
    rows = []
    for line in path.read_text().splitlines() if path.exists() else []:
        try:
            rows.append(json.loads(line)["row"])
        except ValueError:
            pass
    return rows


def test_resume_after_kill_keeps_every_finished_case(tmp_path):
    path = write(tmp_path, b4_grid(CASES, sweep_speeds=400))   # ~0.5 s a case
    out = tmp_path / "out"
    journal = out / JOURNAL
    proc = subprocess.Popen([RIG, "campaign", str(path), "--workers", "1", "--out", str(out)],
                            cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    try:
        end = time.monotonic() + 300
        while len(journal_rows(journal)) < 3:
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < end, "no case finished in 300 s"
            time.sleep(0.05)             # poll interval
    finally:
        os.killpg(proc.pid, signal.SIGKILL)   # the campaign, its scheduler and its worker
        proc.communicate()
    before = journal_rows(journal)
    assert 3 <= len(before) < CASES, "the campaign was not killed mid-way"
    assert not (out / "dataset.parquet").exists()
    with open(journal, "a") as fh:          # what a kill in the middle of a write leaves
        fh.write('{"fingerprint": "0123", "row": {"case": 11, "sta')

    proc = rig_campaign(tmp_path, path, "--workers", 1, "--out", out, "--resume", "--json")
    assert proc.returncode == 0, proc.stderr
    data = result_json(proc)
    assert data["cases"] == data["succeeded"] == CASES and data["resumed"] == len(before)
    rows = read_rows(out)
    assert [r["case"] for r in rows] == list(range(CASES))
    by_case = {r["case"]: r for r in rows}
    for old in before:              # kept as they were: same worker, same wall time
        new = by_case[old["case"]]
        assert new["worker"] == old["worker"] and new["wall_time_s"] == old["wall_time_s"]
    # and the dataset is what every case computes (here, without Dask)
    campaign = load_campaign(path)
    local = [_jsonable(run_case(t, campaign.base.rotor_raw))
             for t in make_tasks(campaign, tmp_path / "x", set(range(CASES)))]
    assert results_only(rows) == results_only(sorted(local, key=lambda r: r["case"]))


def test_resume_runs_only_what_is_missing_and_refuses_another_campaign(tmp_path):
    out = tmp_path / "out"
    path = write(tmp_path, b4_grid(2), "a.yaml")
    assert rig_campaign(tmp_path, path, "--out", out, "--workers", 1).returncode == 0
    lines = (out / JOURNAL).read_text().splitlines()
    data = result_json(rig_campaign(tmp_path, path, "--out", out, "--resume", "--json",
                                    "--workers", 1))
    assert data["resumed"] == 2 and data["succeeded"] == 2        # nothing left to run
    (out / JOURNAL).write_text(lines[0] + "\n")                   # case 1 never finished
    data = result_json(rig_campaign(tmp_path, path, "--out", out, "--resume", "--json",
                                    "--workers", 1))
    assert data["resumed"] == 1 and data["succeeded"] == 2
    assert len(read_rows(out)) == 2
    # without --resume the same campaign starts over, and says what it drops
    again = rig_campaign(tmp_path, path, "--out", out, "--json", "--workers", 1)
    assert result_json(again)["resumed"] == 0
    assert "starting over" in again.stderr and "2 cases of an earlier run dropped" in \
        again.stderr
    proc = rig_campaign(tmp_path, write(tmp_path, b4_grid(3), "b.yaml"), "--out", out,
                        "--resume")
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1, proc.stderr
    assert "other settings" in proc.stderr and "another --out" in proc.stderr


def test_ctrl_c_stops_cleanly_with_the_finished_cases_written(tmp_path):
    """SIGINT to the process group (what a terminal's Ctrl-C sends): exit 130, one line, no
    worker's traceback, the dataset of the cases finished so far."""
    path = write(tmp_path, b4_grid(CASES, sweep_speeds=400))
    out = tmp_path / "out"
    proc = subprocess.Popen([RIG, "campaign", str(path), "--workers", "2", "--out", str(out)],
                            cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    try:
        end = time.monotonic() + 300
        while len(journal_rows(out / JOURNAL)) < 2:
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < end, "no case finished in 300 s"
            time.sleep(0.05)             # poll interval
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
    assert "interrupted; finished cases are in" in err and "--resume" in err
    done = journal_rows(out / JOURNAL)
    assert [r["case"] for r in read_rows(out)] == sorted(r["case"] for r in done)
