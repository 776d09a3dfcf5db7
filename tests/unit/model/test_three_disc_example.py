"""config/rotors/three_disc_two_bearings.yaml: a topology the paper's code could not
describe (three discs on LP, two inter-shaft bearings), checked on its physics and
run through every model command as a process, without any code for it.

Closed forms: a common rigid translation of every body strains only the ground
supports (uᵀKu = Σ k), a common rigid tilt about a plane x0 strains only the supports
(Σ k (x_s − x0)²); M, K, C symmetric, G skew and on its own rotor's discs; the FE
built from the same description plus its shaft sections agrees with the lumped model.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rig_nodes.model import RAD_S_PER_RPM, campbell, load_rotor_config
from rig_nodes.model.modal import mac, modal_analysis
from rig_nodes.model.plausibility import natural_frequencies_hz
from rig_nodes.model.registry import build_model
from rig_nodes.paths import CONFIG_DIR

RIG = str(Path(sys.executable).parent / "rig")
EXAMPLE = CONFIG_DIR / "rotors" / "three_disc_two_bearings.yaml"


@pytest.fixture(scope="module")
def cfg():
    return load_rotor_config(EXAMPLE)


@pytest.fixture(scope="module")
def lumped(cfg):
    return build_model("lumped", cfg)


@pytest.fixture(scope="module")
def fe(cfg):
    return build_model("fe", cfg)


def test_the_description_is_read_as_written(cfg, lumped):
    assert cfg.discs_of("LP") == ["FAN", "LPC", "LPT"] and cfg.discs_of("HP") == ["HPC", "HPT"]
    assert list(cfg.inter_shaft_bearings) == ["IB1", "IB2"]
    assert lumped.n_dof == 20
    assert [c.name for c in lumped.bearing_channels] == [
        f"{n}_{a}" for n in ("B1", "B2", "B3", "B5", "IB1", "IB2") for a in "yz"]
    assert [c.name for c in lumped.probe_channels][:2] == ["FAN_x", "FAN_y"]


@pytest.mark.parametrize("model", ["lumped", "fe"])
def test_matrices_are_symmetric_and_gyroscopics_skew_on_their_own_rotor(cfg, lumped, fe, model):
    s = lumped if model == "lumped" else fe
    for m in (s.M, s.K, s.C):
        assert np.abs(m - m.T).max() <= 1e-12 * np.abs(m).max()
    assert np.all(np.linalg.eigvalsh(s.K) > 0)                    # not a mechanism
    for rotor in ("LP", "HP"):
        g = s.G[rotor]
        assert np.abs(g + g.T).max() == 0.0
        other = [i for d in s.discs.values() if d.rotor != rotor for i in d.dofs]
        assert not g[np.ix_(other, other)].any()
    # Polar inertia of each lumped disc sits at its (θy, θz) pair
    if model == "lumped":
        for name, d in s.discs.items():
            assert s.G[d.rotor][d.dofs[2], d.dofs[3]] == cfg.discs[name].polar_inertia


def rigid_motion(system, x0=None):
    """Every body translating by 1 m (x0 None) or tilting by 1 rad about plane x0 in y."""
    q = np.zeros(system.n_dof)
    for d in system.discs.values():
        if x0 is None:
            q[d.dofs[0]] = 1.0
        else:
            q[d.dofs[0]], q[d.dofs[3]] = d.x - x0, 1.0     # y = (x − x0) θz
    return q


def test_rigid_motions_strain_only_the_ground_supports(cfg, lumped):
    k = lumped.K
    q = rigid_motion(lumped)
    assert q @ k @ q == pytest.approx(sum(s.ky for s in cfg.supports.values()), rel=1e-12)
    x0 = 0.6
    q = rigid_motion(lumped, x0)
    want = sum(s.ky * (s.x - x0) ** 2 for s in cfg.supports.values())
    assert q @ k @ q == pytest.approx(want, rel=1e-10)


def test_lumped_and_fe_agree_on_the_first_modes(lumped, fe):
    f_l, f_fe = natural_frequencies_hz(lumped)[:6], natural_frequencies_hz(fe)[:6]
    assert np.all(np.abs(f_fe / f_l - 1) < 0.05), (f_l, f_fe)
    # Shapes at the disc DOFs (y-plane, standstill): the first two pairs alike.
    from rig_nodes.model.reduction import planar_modes
    _, s_l = planar_modes(lumped, "y", 3)
    _, s_fe = planar_modes(fe, "y", 3)
    rows_l = [d.dofs[0] for d in lumped.discs.values()] + [d.dofs[3] for d in lumped.discs.values()]
    rows_fe = [fe.discs[n].dofs[0] for n in lumped.discs] + [fe.discs[n].dofs[3]
                                                             for n in lumped.discs]
    m = mac(s_l[rows_l], s_fe[rows_fe])
    assert np.all(np.diag(m)[:3] > 0.9), np.diag(m)


def test_forward_1xlp_critical_speeds_agree_between_lumped_and_fe(lumped, fe):
    lp = np.linspace(0, 8000, 120) * RAD_S_PER_RPM
    c_l = [c.lp_rpm for c in campbell(lumped, lp).critical("LP", "forward")]
    c_fe = [c.lp_rpm for c in campbell(fe, lp).critical("LP", "forward")]
    assert len(c_l) >= 2 and len(c_fe) >= 2
    assert np.allclose(c_fe[:2], c_l[:2], rtol=0.05), (c_l, c_fe)


def rig(tmp_path, *argv):
    proc = subprocess.run([RIG, *argv, "--config", str(EXAMPLE)], cwd=tmp_path,
                          capture_output=True, text=True, timeout=600, check=False)
    assert "Traceback" not in proc.stderr
    return proc


def test_model_commands_run_on_the_example_as_processes(tmp_path, lumped):
    f_n = natural_frequencies_hz(lumped)
    modal = rig(tmp_path, "modal", "--json")
    assert modal.returncode == 0, modal.stderr
    modes = json.loads(modal.stdout)["modes"]
    # The damped system's |λ| (ζ ~ 3 %) against the undamped standstill frequencies.
    assert [m["eigenvalue_modulus_hz"] for m in modes[::2]][:3] == pytest.approx(f_n[::2][:3],
                                                                                  rel=2e-3)
    assert [m["frequency_hz"] for m in modes] == pytest.approx(
        [m.frequency_hz for m in modal_analysis(lumped, n_modes=8).modes], rel=1e-9)
    camp = rig(tmp_path, "campbell", "--json", "--speeds", "80")
    assert camp.returncode == 0, camp.stderr
    crits = json.loads(camp.stdout)["critical_speeds"]
    fwd = [c["rpm"] for c in crits if c["excitation"] == "LP" and c["whirl"] == "forward"]
    lp = np.linspace(0, 8000, 80) * RAD_S_PER_RPM
    assert fwd == pytest.approx([c.lp_rpm for c in campbell(lumped, lp).critical("LP")],
                                rel=1e-6)
    unb = rig(tmp_path, "unbalance", "--json", "--speeds", "200", "--unbalance", "LPC:1e-4:0")
    assert unb.returncode == 0, unb.stderr
    data = json.loads(unb.stdout)
    assert set(data["probes_um"]["1xLP"]) == {f"{p}_{a}" for p in ("FAN", "LPC", "LPT", "HPT")
                                              for a in "xy"}
    amp = np.array(data["probes_um"]["1xLP"]["LPC_x"]["amplitude_0pk"])
    peak_rpm = data["lp_rpm"][int(np.argmax(amp))]
    assert min(abs(peak_rpm / c - 1) for c in fwd) < 0.03         # at a forward critical
    bad = rig(tmp_path, "unbalance", "--unbalance", "D2:1e-4:0")
    assert bad.returncode == 2
    assert "--unbalance disc = 'D2': must be one of FAN, LPC, LPT, HPC, HPT" in bad.stderr
    val = rig(tmp_path, "validate", "--json", "--output", str(tmp_path / "val"))
    assert val.returncode == 0, val.stderr
    report = json.loads(val.stdout)
    assert report["accepted"] and (tmp_path / "val" / "validation.md").is_file()
    assert report["coupled"][0]["analytical_hz"] == pytest.approx(f_n[0], rel=1e-6)
