"""Benchmark of the main job: wall time of `rig run` for the default run-up.

Runs the command exactly as a user would (`rig run --json`, a fresh process,
start-up included) on the default schedule (61 s of sim time) and prints the
sim time per wall second end to end (goal >= 15x, `rig_run_rtf`). The phases
(rig up, simulation, analysis) come from its output. The .rrd is written by a
background process after the report (not timed); the bench waits for it to
print its size. Figures:

* rig_run_rtf -- sim seconds per wall second of the whole command
* bag_mb_per_sim_s -- the recorded bag, MB per sim second (goal <= 1.8)
* rrd_mb_per_sim_s -- the run's .rrd, MB per sim second (goal <= 1)
* rig_run_peak_rss_mb -- the largest resident set of `rig run` or any process it
  waited for (its nodes), MB (getrusage of the children: the maximum, not a sum)
"""

import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _util import print_figures

REPO = Path(__file__).resolve().parent.parent


def main():
    rig = Path(sys.executable).parent / "rig"
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        proc = subprocess.run([str(rig), "run", "--json", "--output", f"{tmp}/report",
                               "--bag", f"{tmp}/bag"], capture_output=True, text=True,
                              cwd=REPO, timeout=900)
        wall = time.perf_counter() - t0
        peak_rss_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
        if proc.returncode != 0:
            raise SystemExit(f"rig run failed:\n{proc.stderr[-3000:]}")
        result = json.loads(proc.stdout)
        bag_bytes = sum(p.stat().st_size for p in Path(result["bag"]).rglob("*") if p.is_file())
        rrd = Path(result["rrd"])
        t1 = time.perf_counter()
        while not rrd.exists() and _alive(result.get("rrd_writer_pid")):
            time.sleep(0.1)
        rrd_wait = time.perf_counter() - t1
        rrd_bytes = rrd.stat().st_size if rrd.exists() else float("nan")
    for line in proc.stderr.splitlines():
        if "rig ready" in line or "done in" in line or "analysing" in line:
            print(line.strip())
    sim = result["sim_time_s"]
    print(f"rig run: {sim:.1f} s of sim time in {wall:.2f} s wall (process start included), "
          f"{len(result['critical_speeds'])} critical speeds reported; bag {bag_bytes / 1e6:.1f} "
          f"MB, .rrd {rrd_bytes / 1e6:.1f} MB (ready {rrd_wait:.1f} s after the command ended)")
    print_figures({"rig_run_rtf": sim / wall, "bag_mb_per_sim_s": bag_bytes / 1e6 / sim,
                   "rrd_mb_per_sim_s": rrd_bytes / 1e6 / sim,
                   "rig_run_peak_rss_mb": peak_rss_mb})


def _alive(pid) -> bool:
    if not pid:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


if __name__ == "__main__":
    main()
