"""Counter-rotating HP spool: gyroscopics, whirl, excitation lines and critical speeds
right in both senses, checked against closed forms and an independent computation.

* A described rotor of two uncoupled discs on point supports has closed forms for
  its tilt crossings (Jd ω² − Jp Ω ω − kθ = 0 with the signed spin Ω of the disc).
* `rig campbell --config config/rotors/counter_rotating.yaml --json`, run as a
  process, is checked against a direct eigen-solve written here: M and G assembled
  from the YAML in this file, the line speeds found by root finding on the sorted
  eigenfrequencies (no branch tracking), the whirl read from the time-domain orbit.
* An HP unbalance of the counter-rotating rotor whirls backward, an LP one forward,
  and the HP response peaks at the critical speeds marked as unbalance resonances.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as sl
from scipy.optimize import brentq

from rig_nodes.model import RAD_S_PER_RPM, campbell, load_rotor_config
from rig_nodes.model.config import rotor_config_from_dict
from rig_nodes.model.lumped import build_lumped
from rig_nodes.model.registry import build_model
from rig_nodes.model.unbalance import Unbalance, unbalance_response
from rig_nodes.paths import CONFIG_DIR
from rig_nodes.validation import load_yaml

RIG = str(Path(sys.executable).parent / "rig")
COUNTER = CONFIG_DIR / "rotors" / "counter_rotating.yaml"


def param(value, unit, meaning="m"):
    return {"value": value, "unit": unit, "meaning": meaning}


def two_disc_rotor(ratio: float):
    """Disc L (LP) and disc H (HP), each centred between two supports at ±a, no
    bearing between them: translation 2k/m, tilt kθ = 2 k a², decoupled."""
    k = 1.0e6

    def disc(rotor, x, m, jd, jp):
        return {"rotor": rotor, "x": param(x, "m"), "mass": param(m, "kg"),
                "diametral_inertia": param(jd, "kg*m^2"), "polar_inertia": param(jp, "kg*m^2")}

    def support(d, x):
        return {"disc": d, "x": param(x, "m"), "ky": param(k, "N/m"), "kz": param(k, "N/m"),
                "cy": param(0.0, "N*s/m"), "cz": param(0.0, "N*s/m")}

    raw = {"speed_ratio": param(ratio, "1"),
           "discs": {"L": disc("LP", 0.5, 8.0, 0.1, 0.05), "H": disc("HP", 1.5, 5.0, 0.1, 0.04)},
           "supports": {"SL1": support("L", 0.38), "SL2": support("L", 0.62),
                        "SH1": support("H", 1.4), "SH2": support("H", 1.6)},
           "unbalance": [], "probes": [{"name": "L", "disc": "L", "offset": param(0.0, "m")}]}
    return rotor_config_from_dict(raw), k


def tilt_crossing(jd, jp, k_theta, spin_per_line, direction):
    """Line speed ω (rad/s) where a tilt mode of whirl `direction` (+1 forward, −1
    backward, LP frame) meets the line ω: the mode has frequency direction·ω and the
    disc spins at spin_per_line·ω: Jd ω² − Jp (s ω)(d ω) − kθ = 0."""
    den = jd - jp * spin_per_line * direction
    return math.sqrt(k_theta / den) if den > 0 else None


@pytest.mark.parametrize("ratio", [-1.5, 1.5])
def test_tilt_crossings_of_a_two_disc_rotor_match_the_closed_forms(ratio):
    cfg, k = two_disc_rotor(ratio)
    system = build_lumped(cfg)
    result = campbell(system, np.linspace(0.0, 9000.0, 181) * RAD_S_PER_RPM, n_modes=8)
    kt = {"L": 2 * k * 0.12**2, "H": 2 * k * 0.1**2}
    d = cfg.discs
    expected = []
    for direction, whirl in ((1, "forward"), (-1, "backward")):
        # 1xLP: L spins at the line speed, H at ratio x it.
        for name, spin in (("L", 1.0), ("H", ratio)):
            w = tilt_crossing(d[name].diametral_inertia, d[name].polar_inertia, kt[name],
                              spin, direction)
            if w is not None:
                expected.append(("LP", whirl, w, "forward"))
        # 1xHP: the line is |Ω_HP|; H spins at sign(ratio) x it.
        h = d["H"]
        w = tilt_crossing(h.diametral_inertia, h.polar_inertia, kt["H"], math.copysign(1, ratio),
                          direction)
        if w is not None:
            expected.append(("HP", whirl, w / abs(ratio), "forward" if ratio > 0 else "backward"))
    in_range = [e for e in expected if e[2] < 9000 * RAD_S_PER_RPM]
    assert len(in_range) >= 5
    for source, whirl, lp, excitation_whirl in in_range:
        hits = [c for c in result.critical_speeds if c.excitation == source and c.whirl == whirl
                and abs(c.lp_rpm * RAD_S_PER_RPM / lp - 1) < 1e-6]
        assert len(hits) == 1, (source, whirl, lp / RAD_S_PER_RPM, result.table())
        assert hits[0].excitation_whirl == excitation_whirl
        assert hits[0].unbalance_resonance == (whirl == excitation_whirl)
    # The HP tilt mode resonant with an HP unbalance: Ω_HP² = kθ/(Jd − Jp), the same
    # speed in both senses; counter-rotating it whirls backward in the LP frame.
    h = d["H"]
    resonant = [c for c in result.critical("HP", "backward" if ratio < 0 else "forward")
                if c.unbalance_resonance and c.mode == "" and abs(
                    abs(c.hp_rpm) * RAD_S_PER_RPM - math.sqrt(kt["H"] / (h.diametral_inertia
                                                                       - h.polar_inertia))) < 1e-3]
    assert len(resonant) == 1


def test_counter_rotation_changes_only_the_speed_not_the_matrices():
    paper = build_lumped(load_rotor_config())
    counter = build_lumped(load_rotor_config(COUNTER))
    for name in ("M", "K", "C"):
        assert np.array_equal(getattr(paper, name), getattr(counter, name))
        m = getattr(counter, name)
        assert np.abs(m - m.T).max() <= 1e-13 * np.abs(m).max()      # symmetric to round-off
    for rotor in ("LP", "HP"):
        assert np.array_equal(counter.G[rotor], -counter.G[rotor].T)
        assert np.array_equal(paper.G[rotor], counter.G[rotor])
    assert counter.speed_ratio == -1.5
    # Ω_HP G_HP flips with the sense: the gyroscopic matrix at LP 3000 r/min.
    w = 3000 * RAD_S_PER_RPM
    assert np.allclose(counter.gyroscopic(w, counter.hp_speed(w)),
                       w * paper.G["LP"] - 1.5 * w * paper.G["HP"])


# ------------------------------------------------- independent computation of the CLI's list

def independent_matrices():
    """M and G per unit spin written from the YAML here (Eqs. 1-3: m, Jd on the diagonal,
    ±Jp between θy and θz of each disc); K and C from the model (they do not depend on
    the sense of rotation and are checked against Eq. 9 in test_model_structure.py)."""
    raw = load_yaml(COUNTER)
    names = list(raw["discs"])
    n = 4 * len(names)
    m, g = np.zeros((n, n)), {"LP": np.zeros((n, n)), "HP": np.zeros((n, n))}
    for i, name in enumerate(names):
        d = raw["discs"][name]
        mass, jd, jp = (d[k]["value"] for k in ("mass", "diametral_inertia", "polar_inertia"))
        m[4 * i:4 * i + 4, 4 * i:4 * i + 4] = np.diag([mass, mass, jd, jd])
        g[d["rotor"]][4 * i + 2, 4 * i + 3] = jp
        g[d["rotor"]][4 * i + 3, 4 * i + 2] = -jp
    system = build_lumped(load_rotor_config(COUNTER))
    return m, system.K, system.C, g, raw["speed_ratio"]["value"], names


def modes(mats, omega_lp):
    m, k, c, g, ratio, _ = mats
    n = m.shape[0]
    damping = c + omega_lp * g["LP"] + ratio * omega_lp * g["HP"]
    a = np.block([[np.zeros((n, n)), np.eye(n)],
                  [-np.linalg.solve(m, k), -np.linalg.solve(m, damping)]])
    lam, vec = sl.eig(a)
    keep = lam.imag > 1e-6
    order = np.argsort(lam.imag[keep])
    return lam[keep][order], vec[:n, keep][:, order]


def orbit_whirl(shape, m) -> str:
    """Forward if the time-domain orbits, mass-weighted, turn from +y to +z."""
    t = np.linspace(0.0, 2 * math.pi, 64, endpoint=False)
    turn = 0.0
    for i in range(0, len(shape), 4):
        y, z = (np.real(shape[i + j] * np.exp(1j * t)) for j in (0, 1))
        ty, tz = (np.real(shape[i + j] * np.exp(1j * t)) for j in (2, 3))
        # signed area of the (y, z) orbit, and of the tilt vector (θz, −θy)
        turn += m[i, i] * np.sum(y * np.roll(z, -1) - z * np.roll(y, -1))
        turn += m[i + 2, i + 2] * np.sum(tz * np.roll(-ty, -1) - (-ty) * np.roll(tz, -1))
    return "forward" if turn > 0 else "backward"


def independent_crossings(mats, lp_max_rpm, n_low, cap_hz):
    """(excitation, lp r/min, whirl) of every crossing of the j-th lowest eigenfrequency
    (j < n_low) with the 1xLP and 1xHP lines, below cap_hz, by root finding."""
    ratio = mats[4]
    grid = np.linspace(1.0, lp_max_rpm, 400) * RAD_S_PER_RPM
    freqs = np.array([modes(mats, w)[0].imag[:n_low] for w in grid])
    out = []
    for source, per in (("LP", 1.0), ("HP", abs(ratio))):
        for j in range(n_low):
            g = freqs[:, j] - per * grid
            for i in np.nonzero(np.sign(g[:-1]) != np.sign(g[1:]))[0]:
                w = brentq(lambda x, j=j, per=per: modes(mats, x)[0].imag[j] - per * x,
                           grid[i], grid[i + 1], xtol=1e-10)
                if per * w / (2 * math.pi) > cap_hz:
                    continue
                _, vec = modes(mats, w)
                out.append((source, w / RAD_S_PER_RPM, orbit_whirl(vec[:, j], mats[0])))
    return out


@pytest.fixture(scope="module")
def cli_result():
    proc = subprocess.run([RIG, "campbell", "--config", str(COUNTER), "--json"],
                          capture_output=True, text=True, timeout=300, check=False)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


def test_campbell_cli_of_the_counter_rotating_rotor_matches_a_direct_eigen_solve(cli_result):
    mats = independent_matrices()
    crits = cli_result["critical_speeds"]
    assert {c["excitation"] for c in crits} == {"LP", "HP"}
    for c in crits:
        # at the listed speeds, HP runs backward at 1.5 x LP, and a mode of the listed
        # whirl sits on the line
        assert c["hp_rpm"] == pytest.approx(-1.5 * c["rpm"], rel=1e-12)
        line = (c["rpm"] if c["excitation"] == "LP" else abs(c["hp_rpm"])) * RAD_S_PER_RPM
        lam, vec = modes(mats, c["rpm"] * RAD_S_PER_RPM)
        j = int(np.argmin(np.abs(lam.imag - line)))
        assert abs(lam[j].imag / line - 1) < 1e-6
        assert orbit_whirl(vec[:, j], mats[0]) == c["whirl"]
        assert c["excitation_whirl"] == ("forward" if c["excitation"] == "LP" else "backward")
        assert c["unbalance_resonance"] == (c["whirl"] == c["excitation_whirl"])
    # Completeness: every crossing of the four lowest modes below 100 Hz is listed.
    mine = independent_crossings(mats, 8000.0, 8, 100.0)
    listed = [(c["excitation"], c["rpm"], c["whirl"]) for c in crits
              if c["frequency_hz"] <= 100.0]
    assert len(mine) == len(listed) >= 6
    for source, rpm, whirl in mine:
        assert any(s == source and w == whirl and abs(r / rpm - 1) < 1e-6
                   for s, r, w in listed), (source, rpm, whirl, listed)
    # The HP unbalance drives backward modes: they exist on the 1xHP line.
    assert any(c["excitation"] == "HP" and c["whirl"] == "backward" and c["unbalance_resonance"]
               for c in crits)


def test_an_hp_unbalance_on_a_counter_rotating_spool_whirls_backward(cli_result):
    system = build_lumped(load_rotor_config(COUNTER))
    m = system.M
    lp = np.linspace(500.0, 8000.0, 1501) * RAD_S_PER_RPM
    hp_only = unbalance_response(system, [Unbalance("D4", 5e-5)], lp)
    lp_only = unbalance_response(system, [Unbalance("D2", 1e-4)], lp)
    assert np.all(hp_only.hp_speeds < 0)
    for k in (200, 700, 1200):
        # Time-domain orbits: q(t) = Re(Q e^{iΩt}) with the signed Ω of each spool.
        def turn(q, omega):
            t = np.linspace(0, 2 * math.pi / abs(omega), 64, endpoint=False)
            y = np.real(q[0::4, None] * np.exp(1j * omega * t))
            z = np.real(q[1::4, None] * np.exp(1j * omega * t))
            area = np.sum(y * np.roll(z, -1, axis=1) - z * np.roll(y, -1, axis=1), axis=1)
            return np.diag(m)[0::4] @ area
        assert turn(hp_only.dof["1xHP"][k], hp_only.hp_speeds[k]) < 0     # backward
        assert turn(lp_only.dof["1xLP"][k], lp[k]) > 0                     # forward
    # The HP-unbalance response at the HPT probe peaks at the listed 1xHP resonances.
    amp = np.abs(hp_only.probes("1xHP")[:, hp_only.probe_names().index("D4_x")])
    peaks = [lp[i] / RAD_S_PER_RPM for i in range(1, len(lp) - 1)
             if amp[i] > amp[i - 1] and amp[i] > amp[i + 1] and amp[i] > 0.2 * amp.max()]
    resonant = [c["rpm"] for c in cli_result["critical_speeds"]
                if c["excitation"] == "HP" and c["unbalance_resonance"]]
    assert peaks
    for p in peaks:
        assert min(abs(p / r - 1) for r in resonant) < 0.01, (p, resonant)


def test_fe_model_of_the_counter_rotating_rotor_agrees_with_the_lumped_one():
    """Both models from the same description: the 1xHP crossings an HP unbalance drives
    (backward) and the forward 1xLP ones agree to the models' known few per cent."""
    cfg = load_rotor_config(COUNTER)
    lp = np.linspace(0.0, 6000.0, 100) * RAD_S_PER_RPM
    out = {}
    for model in ("lumped", "fe"):
        r = campbell(build_model(model, cfg), lp, n_modes=6)
        out[model] = ([c.lp_rpm for c in r.critical("HP", "backward") if c.unbalance_resonance],
                      [c.lp_rpm for c in r.critical("LP", "forward")])
        assert all(c.excitation_whirl == "backward" for c in r.critical_speeds
                   if c.excitation == "HP")
    for lumped, fe in zip(out["lumped"], out["fe"]):
        assert len(lumped) >= 2 and len(fe) >= 2
        assert np.allclose(fe[:2], lumped[:2], rtol=0.05), (lumped, fe)


def test_plots_draw_the_excitation_lines_at_n_times_the_speed_magnitude(tmp_path):
    from rig_nodes.viz.model_scene import campbell_geometry
    system = build_lumped(load_rotor_config(COUNTER))
    result = campbell(system, np.linspace(0.0, 6000.0, 40) * RAD_S_PER_RPM, n_modes=4)
    lines = campbell_geometry(result).excitations
    assert np.allclose(lines["1xHP"][:, 1], 1.5 * lines["1xHP"][:, 0])    # c/min vs LP r/min
    assert np.allclose(lines["1xLP"][:, 1], lines["1xLP"][:, 0])
    png = result.plot(tmp_path / "campbell.png")
    assert Path(png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
