"""Benchmark of `rig campaign` on Dask: cases per second on an embedded LocalCluster.

Printed last (one `name: value` a line):
- campaign_model_cases_per_s_2workers: model cases (Campbell 200 speeds, standstill modes,
  unbalance response) of the b4_sensitivity grid, 2 worker processes;
- campaign_run_cases_per_s_2workers: run cases of the default run-up
  (config/schedules/runup.yaml, 61 s of sim time each: rig simulate + the offline analyzer);
- campaign_scaling_2workers: run cases/s on 2 workers over 1 (goal >= 1.8; it needs two
  free cores), and campaign_scaling_2workers_model for the model cases;
- campaign_engine_overhead_per_case_ms: what the engine adds to each case, whatever the
  case: a Dask round trip of an empty task on 1 worker (map, as_completed, result) plus
  the journal line fsync'ed per finished case (store.py); also printed: model cases per
  case on 1 worker minus in this process (the same cases; noisy on a shared machine).

Each cluster is started and warmed (imports, numba compilation) on every worker before
timing; the time is the client's from submitting the cases to the last row back.
Options: --model-cases N (default 40), --run-cases N per worker (default 2).
"""

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _util import print_figures

from rig_nodes.campaign.cases import run_case
from rig_nodes.campaign.engine import Engine, make_tasks
from rig_nodes.campaign.spec import campaign_from_dict

B4 = ["inter_shaft_bearing.B4.ky", "inter_shaft_bearing.B4.kz"]


def model_campaign(n):
    return campaign_from_dict({
        "name": "bench_model", "kind": "model", "seed": 1, "base": {},
        "design": {"grid": [{"name": "B4", "paths": B4,
                             "log": {"from": 1e6, "to": 1e8, "points": n}}]}})


def run_campaign(n):
    return campaign_from_dict({
        "name": "bench_run", "kind": "run", "seed": 1, "base": {"schedule": "runup"},
        "design": {"random": {"cases": n, "parameters": [
            {"path": "unbalance[0].amount", "lognormal": {"median": 1e-4, "sigma": 0.3}}]}}})


def _noop(i):
    return i


def engine_overhead_s(engine, n=400):
    """Per case: a Dask round trip of an empty task, and one journal line on disk."""
    import tempfile

    from distributed import as_completed

    from rig_nodes.campaign.store import CampaignStore
    engine.client.gather(engine.client.map(_noop, range(20), pure=False))   # warm
    t0 = time.perf_counter()
    for fut in as_completed(engine.client.map(_noop, range(n), pure=False)):
        fut.result()
    dask_s = (time.perf_counter() - t0) / n
    row = {"case": 0, "name": "x", "status": "succeeded", **{f"m{i}": 1.0 for i in range(80)}}
    with tempfile.TemporaryDirectory() as tmp:
        store = CampaignStore(tmp)
        t0 = time.perf_counter()
        for _ in range(n):
            store.append("0123", row)
        journal_s = (time.perf_counter() - t0) / n
    return dask_s, journal_s


def _warm(task, base):
    run_case(task, base)
    return True


def timed(engine, campaign, tasks, warm_tasks):
    """Seconds from submitting `tasks` to the last row, after warming every worker."""
    engine.client.run(_warm, warm_tasks[0], campaign.base.rotor_raw)
    rows = []
    t0 = time.perf_counter()
    engine.run(tasks, campaign.base.rotor_raw, rows.append)
    elapsed = time.perf_counter() - t0
    failed = [r for r in rows if r["status"] != "succeeded"]
    if failed:
        raise SystemExit(f"bench: {len(failed)} cases failed: {failed[0]['error']}")
    return elapsed


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model-cases", type=int, default=40)
    ap.add_argument("--run-cases", type=int, default=2, help="run cases per worker")
    args = ap.parse_args()
    out = Path("/tmp")
    mc = model_campaign(args.model_cases)
    m_tasks = make_tasks(mc, out, {c.index for c in mc.cases})
    rc = run_campaign(2 * args.run_cases)
    r_tasks = make_tasks(rc, out, {c.index for c in rc.cases})
    warm_run = dict(r_tasks[0], duration_s=2.0)

    # in this process: the cases' own cost
    for t in m_tasks[:2]:
        run_case(t, mc.base.rotor_raw)
    t0 = time.perf_counter()
    for t in m_tasks:
        run_case(t, mc.base.rotor_raw)
    inprocess = (time.perf_counter() - t0) / len(m_tasks)

    results = {}
    for workers in (1, 2):
        with Engine(workers) as engine:
            if workers == 1:
                dask_s, journal_s = engine_overhead_s(engine)
            results[("model", workers)] = len(m_tasks) / timed(engine, mc, m_tasks, m_tasks)
            tasks = r_tasks[:workers * args.run_cases]
            results[("run", workers)] = len(tasks) / timed(engine, rc, tasks, [warm_run])
        print(f"{workers} worker(s): {results[('model', workers)]:.2f} model cases/s, "
              f"{results[('run', workers)]:.3f} run cases/s", flush=True)
    print(f"model case in this process: {inprocess * 1e3:.1f} ms, through Dask on 1 worker: "
          f"{1e3 / results[('model', 1)]:.1f} ms; engine: Dask round trip "
          f"{dask_s * 1e3:.2f} ms + journal line {journal_s * 1e3:.2f} ms per case")
    print("the machine is shared: scaling needs two idle cores")
    overhead = dask_s + journal_s
    print_figures({
        "campaign_model_cases_per_s_2workers": results[("model", 2)],
        "campaign_run_cases_per_s_2workers": results[("run", 2)],
        "campaign_scaling_2workers": results[("run", 2)] / results[("run", 1)],
        "campaign_scaling_2workers_model": results[("model", 2)] / results[("model", 1)],
        "campaign_engine_overhead_per_case_ms": overhead * 1e3,
    })


if __name__ == "__main__":
    main()
