"""Every script in examples/ runs as docs/api.md shows it, and prints what it should.

Each runs as its own process (as a user runs it) from a scratch folder; what it
prints is checked against the model by an independent route (Table 1 of the
paper; the frequency-domain steady-state peak for the tracked run-up).
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rig_nodes.model import build_lumped, default_unbalances, load_rotor_config
from rig_nodes.run.report import steady_state_peaks

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"


def run_example(name: str, tmp_path: Path, *args: str) -> str:
    done = subprocess.run([sys.executable, str(EXAMPLES / name), *args], check=False,
                          cwd=tmp_path,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_every_example_is_tested():
    assert {p.name for p in EXAMPLES.glob("*.py")} == {
        "build_rotor_and_campbell.py", "simulate_runup.py", "track_orders.py"}


def test_build_rotor_and_campbell(tmp_path):
    out = run_example("build_rotor_and_campbell.py", tmp_path, str(tmp_path))
    crit = [float(x) for x in re.findall(r"forward critical: ([\d.]+) r/min", out)]
    assert crit == pytest.approx([3528.0, 4524.0], abs=0.5)          # the paper's Table 1
    assert (tmp_path / "campbell.png").stat().st_size > 10_000
    assert "forward" in out and "backward" in out


def test_simulate_runup(tmp_path):
    out = run_example("simulate_runup.py", tmp_path)
    rows = re.findall(r"(\d+)-\s*(\d+) r/min: D1_x\s+([\d.]+) um pk-pk", out)
    assert len(rows) == 5
    top = max(rows, key=lambda r: float(r[2]))
    assert int(top[0]) <= 3528 + 200 and int(top[1]) >= 3528 - 200   # the first critical


def test_track_orders(tmp_path):
    out = run_example("track_orders.py", tmp_path)
    got = [float(x) for x in re.findall(r"steady state ([\d.]+)", out)]
    raw = [float(x) for x in re.findall(r"run-up peak ([\d.]+)", out)]
    cfg = load_rotor_config()
    peaks = steady_state_peaks(build_lumped(cfg), default_unbalances(cfg),
                               np.arange(2500.0, 5500.0, 1.0), ratio=1.5)[("1xLP", "D1_x")]
    assert len(got) == 2
    for g, r in zip(got, raw):
        ref = peaks[np.argmin(np.abs(peaks - g))]
        assert g == pytest.approx(ref, rel=0.002) and r > ref      # 0.2 %; the raw peak late
