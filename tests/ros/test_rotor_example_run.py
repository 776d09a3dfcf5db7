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

from rig_nodes.model import RAD_S_PER_RPM, campbell, load_rotor_config
from rig_nodes.model.registry import build_model
from rig_nodes.paths import CONFIG_DIR

from ros_processes import venv_python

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


COUNTER = CONFIG_DIR / "rotors" / "counter_rotating.yaml"
COUNTER_SCHEDULE = """\
description: counter-rotating sweep LP 1800 -> 2600 r/min at 100 r/min/s, HP = -1.5 x LP
lp:
  start: 1800
  segments:
    - {kind: hold, duration: 1}
    - {kind: ramp, to: 2600, rate: 100}
    - {kind: hold, duration: 1}
hp:
  ratio: -1.5
"""


def orbit_turn(x: complex, y: complex, omega: float) -> float:
    """Signed area of the orbit (probe x along +y, probe y along +z) of Re(a e^{iΩt}),
    Ω signed: > 0 turns +y -> +z (forward in the LP frame), < 0 backward."""
    t = np.linspace(0, 2 * np.pi / abs(omega), 64, endpoint=False)
    py, pz = np.real(x * np.exp(1j * omega * t)), np.real(y * np.exp(1j * omega * t))
    return float(np.sum(py * np.roll(pz, -1) - pz * np.roll(py, -1)))


def test_counter_rotating_run_meets_its_backward_1xhp_critical(spawn, tmp_path):
    """HP at -1.5 x LP: the HP unbalance drives the backward mode at LP 2276 r/min
    (HP -3415 r/min); the run finds it there and its recorded orbit turns backward."""
    system = build_model("lumped", load_rotor_config(COUNTER))
    model = next(c for c in campbell(system, np.linspace(0, 3000, 80) * RAD_S_PER_RPM)
                 .critical("HP", "backward") if c.unbalance_resonance)
    assert model.hp_rpm < 0
    schedule = tmp_path / "sweep.yaml"
    schedule.write_text(COUNTER_SCHEDULE)
    run = spawn([RIG, "run", "--config", str(COUNTER), "--schedule", str(schedule),
                 "--output", str(tmp_path / "report"), "--bag", str(tmp_path / "bag"),
                 "--json"], name="rig-run")
    assert run.wait_exit(SAFEGUARD_S) == 0, run.logs()
    result = json_tail(run.stdout())
    hp = [c for c in result["critical_speeds"] if c["order"] == "1xHP" and c["probe"] == "D4_x"]
    assert len(hp) == 1, result["critical_speeds"]
    c = hp[0]
    assert c["predicted_rpm"] == pytest.approx(model.hp_rpm, rel=1e-6)    # signed, backward
    assert c["measured_rpm"] < 0 and abs(c["measured_rpm"] / model.hp_rpm - 1) < 0.02
    assert 5 < c["amplification_factor"] < 100
    # The recorded 1xHP orbit at the HPT disc at the measured critical: backward.
    rows = [line.split(",") for line in
            (tmp_path / "report" / "analysis" / "bode.csv").read_text().splitlines()[1:]]
    phasor = {}
    for probe in ("D4_x", "D4_y"):
        pts = [(float(r[3]), float(r[4]), float(r[7])) for r in rows
               if r[1] == "1xHP" and r[2] == probe]
        speed, amp, phase = min(pts, key=lambda p: abs(p[0] - c["measured_rpm"]))
        phasor[probe] = amp * np.exp(1j * np.radians(phase))
    # The tracker reports an order whose frequency is negative (1xHP of an HP turning
    # backward) against the forward-turning carrier, -Psi_HP: its phasor is the conjugate
    # of the one against Psi_HP (docs/orders_and_spectra.md), i.e. the same orbit turning
    # at +|Omega| (Re(a e^{-i w t}) = Re(conj(a) e^{i w t})).
    assert orbit_turn(phasor["D4_x"], phasor["D4_y"], abs(speed) * RAD_S_PER_RPM) < 0
