"""Every model command with every output option, as its own process, exactly as the
README writes it (`.venv/bin/rig unbalance --plot bode.png`, ...): exit 0, the PNG
written, the JSON parsed, and a physical number checked in what was printed."""

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rig_nodes.model import RAD_S_PER_RPM, campbell, load_rotor_config
from rig_nodes.model.plausibility import natural_frequencies_hz
from rig_nodes.model.registry import build_model

RIG = str(Path(sys.executable).parent / "rig")
PNG = b"\x89PNG\r\n\x1a\n"
OUTPUTS = {"neither": [], "json": ["--json"], "plot": ["--plot", "out.png"],
           "both": ["--plot", "out.png", "--json"]}
MODELS = ("lumped", "fe")


def rig(cwd, *argv, timeout=300):
    return subprocess.run([RIG, *argv], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout)


@pytest.fixture(scope="module")
def truth():
    """Per model: the standstill natural frequencies and the first two forward 1xLP
    critical speeds, computed in this process (for the lumped model, Table 1)."""
    cfg = load_rotor_config()
    out = {}
    for name in MODELS:
        system = build_model(name, cfg)
        c = campbell(system, np.linspace(0, 8000, 60) * RAD_S_PER_RPM)
        out[name] = {"f_n": natural_frequencies_hz(system),
                     "critical": [x.lp_rpm for x in c.critical("LP", "forward")][:2]}
    assert [round(x) for x in out["lumped"]["critical"]] == [3528, 4524]
    return out


def finished(proc, tmp_path, output):
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr and proc.stderr == ""
    if "plot" in OUTPUTS[output] or "--plot" in OUTPUTS[output]:
        png = tmp_path / "out.png"
        assert png.read_bytes()[:8] == PNG and png.stat().st_size > 10_000
    else:
        assert not (tmp_path / "out.png").exists()
    if "--json" in OUTPUTS[output]:
        return json.loads(proc.stdout)
    return proc.stdout


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("output", OUTPUTS)
def test_modal(tmp_path, truth, model, output):
    out = finished(rig(tmp_path, "modal", "--model", model, *OUTPUTS[output]), tmp_path, output)
    if isinstance(out, dict):
        first = out["modes"][0]["eigenvalue_modulus_hz"]
    else:
        assert ("plot: out.png" in out) == (output == "plot")
        row = next(line for line in out.splitlines() if line.split()[:1] == ["1"])
        first = float(row.split()[2])                   # f_n [Hz], printed to 0.01 Hz
    # |λ| of the damped mode; the undamped ω_n differs by O(ζ²) (ζ ≈ 2.7 %): 0.1 %.
    assert first == pytest.approx(truth[model]["f_n"][0], rel=1e-3)
    # Lumped vs FE: the same rig (rig validate); the first mode agrees within 1 %.
    assert first == pytest.approx(truth["lumped"]["f_n"][0], rel=0.01)


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("output", OUTPUTS)
def test_campbell(tmp_path, truth, model, output):
    out = finished(rig(tmp_path, "campbell", "--model", model, "--speeds", "60",
                       *OUTPUTS[output]), tmp_path, output)
    if isinstance(out, dict):
        fwd = [c["rpm"] for c in out["critical_speeds"]
               if c["excitation"] == "LP" and c["whirl"] == "forward" and c["order"] == 1]
    else:
        fwd = [float(line.split()[0]) for line in out.splitlines()
               if re.search(r"\s1xLP\s+forward\s", line)]
    assert fwd[:2] == pytest.approx(truth[model]["critical"], abs=0.06)
    # Table 1: 3528 and 4524 r/min (the lumped model's); the FE within 5 %.
    assert fwd[:2] == pytest.approx([3528.0, 4524.0], rel=0.05)


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("output", OUTPUTS)
def test_unbalance(tmp_path, truth, model, output):
    out = finished(rig(tmp_path, "unbalance", "--model", model, "--speeds", "400",
                       *OUTPUTS[output]), tmp_path, output)
    if isinstance(out, dict):
        lp = np.array(out["lp_rpm"])
        peak = {p: lp[int(np.argmax(out["probes_um"]["1xLP"][p]["amplitude_0pk"]))]
                for p in ("D2_x", "D4_x")}
        amp = max(out["probes_um"]["1xLP"]["D2_x"]["amplitude_0pk"])
        pkpk = max(out["probes_um"]["1xLP"]["D2_x"]["amplitude_pkpk"])
        assert pkpk == pytest.approx(2 * amp)
    else:
        rows = {tuple(line.split()[:2]): line.split() for line in out.splitlines()
                if re.match(r"\s+D\d_[xy]\s+1x(LP|HP)\s", line)}
        peak = {p: float(rows[(p, "1xLP")][4]) for p in ("D2_x", "D4_x")}
        amp = float(rows[("D2_x", "1xLP")][2])
        assert float(rows[("D2_x", "1xLP")][3]) == pytest.approx(2 * amp, abs=0.01)
    # The default LP unbalance (1e-4 kg*m on D2) rings the HPT probe at the first
    # critical speed (LPT bending + HP translation) and the LPT probe near the second.
    first, second = truth[model]["critical"]
    assert peak["D4_x"] == pytest.approx(first, rel=0.01)
    assert peak["D2_x"] == pytest.approx(second, rel=0.02)
    assert 10 < amp < 1000                                    # um 0-pk: a rig's vibration


@pytest.mark.parametrize("output", ["neither", "json", "output"])
def test_calibrate(tmp_path, output):
    argv = {"neither": [], "json": ["--json"], "output": ["--output", "cal.yaml"]}[output]
    proc = rig(tmp_path, "calibrate", "--targets", "3528", "4524", *argv)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    if output == "json":
        data = json.loads(proc.stdout)
        assert data["achieved_rpm"] == pytest.approx([3528.0, 4524.0], rel=1e-5)
        assert data["factors"]["B3"] == pytest.approx(1.0, abs=1e-3)   # already calibrated
    else:
        crit = [float(x) for x in re.findall(r"model ([0-9.]+) r/min", proc.stdout)]
        assert crit == pytest.approx([3528.0, 4524.0], rel=1e-5)
    if output == "output":
        cal = load_rotor_config(tmp_path / "cal.yaml")
        assert cal.supports["B3"].ky == pytest.approx(load_rotor_config().supports["B3"].ky,
                                                      rel=1e-3)


@pytest.mark.parametrize("output", ["neither", "json"])
def test_validate(tmp_path, output):
    argv = ["--json"] if output == "json" else []
    proc = rig(tmp_path, "validate", "--output", str(tmp_path / "val"), *argv)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    if output == "json":
        first = json.loads(proc.stdout)["coupled"][0]
        assert first["analytical_hz"] == pytest.approx(57.8, abs=0.1)
        assert abs(first["relative_error"]) < 0.02
    else:
        assert "acceptance met" in proc.stdout
    assert (tmp_path / "val" / "validation.md").exists()
