"""The simulator refuses what it cannot integrate and stops when its outputs diverge."""

import math
import re
from dataclasses import replace

import numpy as np
import pytest

from rig_nodes.errors import ConfigError
from rig_nodes.model import RAD_S_PER_RPM, build_lumped, load_rotor_config, modal_analysis
from rig_nodes.model.fe import build_fe, fe_config_of
from rig_nodes.model.plausibility import natural_frequencies_hz
from rig_nodes.sim import SimConfig, Simulator, sim_config
from rig_nodes.sim.simulator import SimulationDiverged

from simple_rotors import jeffcott

FS = 20000.0


def test_a_growing_mode_stops_the_run_when_a_probe_passes_one_metre():
    # Jeffcott rotor with a negative damper c = -200 N*s/m on its 10 kg disc: the
    # translation mode grows as e^{σt}, σ = -c / 2m = 10 1/s (closed form).
    system = jeffcott(m=10.0, c=-200.0)
    mode = modal_analysis(system).modes[0]
    sigma = mode.eigenvalue.real
    assert sigma == pytest.approx(10.0, rel=1e-9)
    sim = Simulator(system, [], SimConfig())
    amp = 5e-4                      # probe J_x(t) = 2 amp e^{σt} cos(ω_d t): 1 mm at t = 0
    sim.set_state(2 * np.real(mode.shape) * amp, 2 * np.real(mode.eigenvalue * mode.shape) * amp)
    t_one_metre = math.log(1.0 / (2 * amp)) / sigma            # 0.691 s
    blocks = []
    with pytest.raises(SimulationDiverged) as err:
        for _ in range(20):
            blocks.append(sim.run(2000))
    # Every published block is physical: the envelope was still below 1 m.
    assert len(blocks) == int(t_one_metre / 0.1)
    peak = np.abs(blocks[-1].probes_um).max() * 1e-6
    assert peak == pytest.approx(2 * amp * math.exp(sigma * len(blocks) * 0.1), rel=0.02)
    assert peak < 1.0
    t_stop = float(re.search(r"diverged at t = ([0-9.]+) s: probe J_[xy] = ", str(err.value))[1])
    # |cos| reaches 1 twice per period: the first sample beyond 1 m is within half a period.
    assert t_one_metre <= t_stop <= t_one_metre + 0.5 / mode.frequency_hz + 1e-4
    with pytest.raises(SimulationDiverged, match="diverged at t = "):
        sim.run(10)                 # and it stays stopped


def test_a_non_finite_probe_names_its_channel_and_time():
    cfg = load_rotor_config()
    sim = Simulator(build_lumped(cfg), [], SimConfig())
    displacement_um = np.zeros((100, len(sim.probe_names)))
    displacement_um[40:, 3] = np.nan
    with pytest.raises(SimulationDiverged,
                       match=rf"at t = 0.0020 s: probe {sim.probe_names[3]} = nan m; stopped"):
        sim._check_bounded(displacement_um, 0.0)
    displacement_um[40:, 3] = 0.999e6                  # 0.999 m: absurd, but not divergence
    sim._check_bounded(displacement_um, 0.0)


def test_kept_modes_above_nyquist_are_refused():
    cfg = load_rotor_config()
    lumped = build_lumped(cfg)
    top = natural_frequencies_hz(lumped)[-1]                # B1 tilt, 2392 Hz
    with pytest.raises(ConfigError) as err:
        Simulator(lumped, [], SimConfig(sample_rate_hz=4000.0, modal_cutoff_hz=None))
    reported = float(re.search(r"mode at ([0-9.e+]+) Hz", str(err.value))[1])
    assert reported == pytest.approx(top, rel=1e-3)
    assert "above the Nyquist frequency 2000 Hz of sample_rate_hz = 4000" in str(err.value)
    Simulator(lumped, [], SimConfig(sample_rate_hz=5000.0, modal_cutoff_hz=None))  # 2500 Hz
    # The full FE model's beam modes reach 14 MHz: integrating every mode is refused.
    full = build_fe(cfg, replace(fe_config_of(cfg), reduction_modes=0))
    with pytest.raises(ConfigError, match="simulator.modal_cutoff_hz = 0: keeps") as err:
        Simulator(full, [], SimConfig(modal_cutoff_hz=None))
    reported = float(re.search(r"mode at ([0-9.e+]+) Hz", str(err.value))[1])
    assert reported == pytest.approx(natural_frequencies_hz(full)[-1], rel=0.01)


@pytest.mark.parametrize("params,message", [
    ({"sample_rate_hz": 1000.0}, "simulator.modal_cutoff_hz = 600.0: must be <= 500 Hz"),
    ({"sample_rate_hz": 5000.0, "lp_initial_rpm": 30000.0},
     "simulator.lp_initial_rpm = 30000.0: must be <= 23873 r/min at sample_rate_hz = 5000"),
    ({"hp_time_constant_s": 1e-5},
     "simulator.hp_time_constant_s = 1e-05: must be 0 (no lag) or >= one sample, 5e-05 s"),
    ({"rebase_speed_step_rpm": 0.01}, "simulator.rebase_speed_step_rpm = 0.01: must be"),
    ({"sample_rate_hz": 1e300}, "simulator.sample_rate_hz = 1e+300: must be"),
    ({"block_size": 1e9}, "simulator.block_size = 1000000000.0: must be an integer"),
])
def test_simulator_parameters_outside_what_it_can_integrate(params, message):
    with pytest.raises(ConfigError) as err:
        sim_config(params)
    assert message in str(err.value)


def test_the_limits_themselves_are_accepted():
    sim_config({"sample_rate_hz": 1000.0, "modal_cutoff_hz": 500.0})
    sim_config({"sample_rate_hz": 5000.0, "lp_initial_rpm": 23873.0})
    sim_config({"lp_time_constant_s": 0.0, "hp_time_constant_s": 5e-5})


def test_setpoints_faster_than_half_a_radian_per_sample_are_refused():
    cfg = load_rotor_config()
    sim = Simulator(build_lumped(cfg), [], SimConfig(sample_rate_hz=1000.0, modal_cutoff_hz=400.0))
    sim.set_setpoint(500.0, 500.0)                      # 0.5 rad per sample: the limit
    with pytest.raises(ValueError, match="at most 500 rad/s at 1000 Hz"):
        sim.set_setpoint(6000 * RAD_S_PER_RPM, 0.0)     # 628 rad/s
    with pytest.raises(ValueError, match="at most 500 rad/s"):
        sim.run(10, np.full((10, 2), 600.0))
