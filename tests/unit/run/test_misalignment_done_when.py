"""Done-when of issue 13: `rig simulate --fault coupling_misalignment` at a 3000 r/min LP
dwell gives a 2xLP peak at least 10x that of the same run without the fault, in
`rig analyze --json` `peak_response`; and `rig analyze` reports the fault labels."""

import json
import subprocess
import sys
from pathlib import Path

# The drive reaches 3000 r/min from rest in 6 s (500 r/min/s); then 6 s of dwell. The
# peaks are the run's: with the fault, 2xLP crosses modes on the way up as well.
DWELL = """name: dwell_3000
description: LP held at 3000 r/min, HP at 1.5 x LP
lp: {start: 3000, segments: [{kind: hold, duration: 12}]}
hp: {ratio: 1.5}
"""


def run(*args, timeout=600):
    rig = str(Path(sys.executable).parent / "rig")
    proc = subprocess.run([rig, *args], capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return proc.stdout


def test_misalignment_raises_the_2xlp_peak_tenfold(tmp_path):
    schedule = tmp_path / "dwell_3000.yaml"
    schedule.write_text(DWELL)
    peaks, analyses = {}, {}
    for name, extra in (("healthy", []), ("misaligned", ["--fault", "coupling_misalignment"])):
        sim = json.loads(run("simulate", "--schedule", str(schedule), "--bag",
                             str(tmp_path / name), "--json", *extra))
        assert [f["kind"] for f in sim["faults"]] == [k for k in extra[1:]]
        out = json.loads(run("analyze", str(tmp_path / name), "--json", "--no-plots",
                             "--output", str(tmp_path / f"{name}_report")))
        analyses[name] = out
        peaks[name] = {key: v["max_amplitude_0pk_um"] for key, v in out["peak_response"].items()
                       if key.startswith("2xLP ")}
    assert len(peaks["healthy"]) == 8
    for key, healthy in peaks["healthy"].items():
        assert peaks["misaligned"][key] >= 10 * healthy, (key, peaks["misaligned"][key], healthy)
    assert analyses["healthy"]["faults"] == []
    (fault,) = analyses["misaligned"]["faults"]
    assert fault["kind"] == "coupling_misalignment" and fault["acted"]
    assert fault["params"]["parallel_um"] == 200.0
