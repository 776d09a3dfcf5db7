"""Benchmark of the main job: wall time of `rig run` for the default run-up.

Runs the command exactly as a user would (`rig run --json`, a fresh process,
start-up included) on the default schedule (61 s of sim time) and prints the
sim time per wall second end to end. Goal: >= 10x faster than real time.
The phases (rig up, simulation, analysis and .rrd) come from its output.
"""

import json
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
        if proc.returncode != 0:
            raise SystemExit(f"rig run failed:\n{proc.stderr[-3000:]}")
        result = json.loads(proc.stdout)
    for line in proc.stderr.splitlines():
        if "rig ready" in line or "done in" in line or "analysing" in line:
            print(line.strip())
    sim = result["sim_time_s"]
    print(f"rig run: {sim:.1f} s of sim time in {wall:.2f} s wall (process start included), "
          f"{len(result['critical_speeds'])} critical speeds reported")
    print_figures({"rig_run_rtf": sim / wall})


if __name__ == "__main__":
    main()
