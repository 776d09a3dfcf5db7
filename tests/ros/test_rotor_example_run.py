"""The three-disc / two-bearing example (config/rotors/) through `rig run` and
`rig analyze` as processes, without any code for its topology: the run records its
own probe and bearing channels, and the analysis finds the example's first forward
1xLP critical speed where its model puts it.

The schedule sweeps LP 1400 -> 2500 r/min at 100 r/min/s with HP at 1.3 x LP (the
example's ratio), across the model's first forward 1xLP crossing (~2206 r/min).
Waits are for the processes' exit; timeouts are safeguards.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from ros_processes import venv_python

from rig_nodes.model import RAD_S_PER_RPM, campbell, load_rotor_config
from rig_nodes.model.registry import build_model
from rig_nodes.paths import CONFIG_DIR

RIG = str(Path(venv_python()).parent / "rig")
EXAMPLE = CONFIG_DIR / "rotors" / "three_disc_two_bearings.yaml"
SAFEGUARD_S = 600.0
SCHEDULE = """\
description: LP 1400 -> 2500 r/min at 100 r/min/s, HP at 1.3 x LP (three-disc example)
lp:
  start: 1400
  segments:
    - {kind: hold, duration: 1}
    - {kind: ramp, to: 2500, rate: 100}
    - {kind: hold, duration: 1}
hp:
  ratio: 1.3
"""


def json_tail(text: str) -> dict:
    return json.loads(text[text.index("{"):text.rindex("}") + 1])


@pytest.fixture(scope="module")
def model_critical() -> float:
    system = build_model("lumped", load_rotor_config(EXAMPLE))
    crits = campbell(system, np.linspace(0, 3000, 80) * RAD_S_PER_RPM).critical("LP")
    assert 2000 < crits[0].lp_rpm < 2400
    return crits[0].lp_rpm


def test_three_disc_example_runs_and_is_analysed(spawn, tmp_path, model_critical):
    schedule = tmp_path / "sweep.yaml"
    schedule.write_text(SCHEDULE)
    run = spawn([RIG, "run", "--config", str(EXAMPLE), "--schedule", str(schedule),
                 "--output", str(tmp_path / "report"), "--bag", str(tmp_path / "bag"),
                 "--json"], name="rig-run")
    assert run.wait_exit(SAFEGUARD_S) == 0, run.logs()
    result = json_tail(run.stdout())
    assert "Traceback" not in run.stderr()
    assert (tmp_path / "report" / "summary.md").is_file()
    lp = [c for c in result["critical_speeds"] if c["order"] == "1xLP"]
    assert lp, result
    # Measured (a run-up peaks a little late) vs the model's forward crossing.
    assert min(abs(c["measured_rpm"] / model_critical - 1) for c in lp) < 0.02, lp

    analyze = spawn([RIG, "analyze", str(tmp_path / "bag"), "-o", str(tmp_path / "analysis"),
                     "--no-plots", "--json"], name="rig-analyze")
    assert analyze.wait_exit(SAFEGUARD_S) == 0, analyze.logs()
    summary = json_tail(analyze.stdout())
    assert summary["record"]["channels"] == [f"{p}_{a}" for p in ("FAN", "LPC", "LPT", "HPT")
                                             for a in "xy"]
    found = [c["rpm"] for c in summary["critical_speeds"] if c["order"] == "1xLP"]
    assert min(abs(r / model_critical - 1) for r in found) < 0.02, summary["critical_speeds"]
