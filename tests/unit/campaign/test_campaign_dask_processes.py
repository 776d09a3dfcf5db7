"""`rig campaign --scheduler` on a real Dask cluster: a `dask scheduler` and two `dask worker`
processes on localhost, started here, waited for by asking the scheduler (no sleeps); the
cases run in those worker processes and give what a case computes in this process."""

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
from campaign_files import (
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
from rig_nodes.campaign.store import _jsonable

DASK = str(Path(sys.executable).parent / "dask")
READY_TIMEOUT_S = 180.0


def wait_until(what, predicate, procs, timeout=READY_TIMEOUT_S):
    """Poll `predicate` until true; fail at once if a started process has exited."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        for p in procs:
            if p.poll() is not None:
                out = p.stdout.read() if p.stdout else ""
                pytest.fail(f"{what}: {p.args[:2]} exited with {p.returncode}: {out[-2000:]}")
        value = predicate()
        if value:
            return value
        time.sleep(0.1)      # poll interval, not a wait for readiness
    pytest.fail(f"{what}: not within {timeout} s")


def stop(procs):
    """Workers first (a worker whose scheduler has gone retries to reach it), then the
    scheduler."""
    for p in reversed(procs):
        if p.poll() is None:
            p.terminate()
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
    for p in procs:
        try:
            p.wait(timeout=30)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


@pytest.fixture
def cluster(tmp_path):
    """(address, worker pids) of a scheduler and two single-threaded workers."""
    info = tmp_path / "scheduler.json"
    env = dict(os.environ)
    procs = []
    common = {"cwd": tmp_path, "env": env, "stdout": subprocess.PIPE,
              "stderr": subprocess.STDOUT, "text": True}
    try:
        procs.append(subprocess.Popen([DASK, "scheduler", "--host", "127.0.0.1", "--port", "0",
                                       "--no-dashboard", "--scheduler-file", str(info)],
                                      **common))

        def address():
            try:
                return json.loads(info.read_text()).get("address")
            except (OSError, ValueError):
                return None
        addr = wait_until("dask scheduler", address, procs)
        workers = [subprocess.Popen([DASK, "worker", addr, "--nthreads", "1", "--no-nanny",
                                     "--no-dashboard", "--name", f"w{i}"], **common)
                   for i in range(2)]
        procs += workers
        from distributed import Client
        with Client(addr, timeout=60) as client:
            wait_until("two dask workers",
                       lambda: len(client.scheduler_info(n_workers=-1)["workers"]) == 2, procs)
        yield addr, {p.pid for p in workers}
    finally:
        stop(procs)


def test_campaign_runs_on_an_existing_cluster(tmp_path, cluster):
    addr, worker_pids = cluster
    path = write(tmp_path, b4_grid(6))
    proc = rig_campaign(tmp_path, path, "--scheduler", addr, "--out", tmp_path / "out", "--json")
    assert proc.returncode == 0, proc.stderr
    data = result_json(proc)
    assert data["engine"] == "dask" and data["workers"] == 2
    assert data["cases"] == data["succeeded"] == 6 and data["failed"] == 0
    rows = read_rows(tmp_path / "out")
    assert [r["case"] for r in rows] == list(range(6))
    # every case ran in one of the worker processes started above
    pids = {int(r["worker"].rsplit(":", 1)[1]) for r in rows}
    assert pids <= worker_pids
    # and computed what the same case computes here, without Dask
    campaign = load_campaign(path)
    local = [_jsonable(run_case(t, campaign.base.rotor_raw))
             for t in make_tasks(campaign, tmp_path / "local", {0, 5})]
    assert results_only([rows[0], rows[5]]) == results_only(local)
    # the stiffest B4 gives the highest first critical speed
    first = [r["crit_1xLP_1_rpm"] for r in rows]
    assert first == sorted(first)


def test_a_scheduler_that_is_not_there_is_one_line(tmp_path):
    path = write(tmp_path, b4_grid(2))
    proc = rig_campaign(tmp_path, path, "--scheduler", "tcp://127.0.0.1:9", "--out",
                        tmp_path / "out")
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1, proc.stderr
    assert "--scheduler = 'tcp://127.0.0.1:9'" in proc.stderr and "no Dask scheduler" in \
        proc.stderr
