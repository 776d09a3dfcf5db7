"""The .rrd `rig run` writes after its report (run/background_rrd.py)."""

import numpy as np
import pytest

from rig_nodes.model import build_lumped, default_unbalances, load_rotor_config
from rig_nodes.run.background_rrd import (
    MIN_WAVEFORM_RATE_HZ,
    SAMPLES_PER_PERIOD,
    main,
    partial_path,
    waveform_rate_hz,
)
from rig_nodes.testing.sim_bag import write_simulated_bag
from rig_nodes.viz.rrd_read import entity_rows


@pytest.mark.parametrize("top_rpm", [0.0, 3000.0, 9000.0, 9001.0, 20000.0, 50000.0])
def test_the_waveform_rate_keeps_three_samples_per_period_of_2x_the_top_speed(top_rpm):
    rate = waveform_rate_hz(top_rpm)
    two_x_hz = 2 * top_rpm / 60
    assert rate >= SAMPLES_PER_PERIOD * two_x_hz and rate >= MIN_WAVEFORM_RATE_HZ
    assert rate < max(SAMPLES_PER_PERIOD * two_x_hz + 500, MIN_WAVEFORM_RATE_HZ + 1)
    assert rate % 500 == 0


def test_the_default_run_up_keeps_1000_samples_per_second():
    assert waveform_rate_hz(9000.0) == 1000.0       # HP 1.5 x 6000 r/min: 2xHP = 300 Hz


def test_the_recording_appears_whole_with_the_chosen_rate(tmp_path):
    cfg = load_rotor_config()
    bag = write_simulated_bag(tmp_path / "bag", build_lumped(cfg), default_unbalances(cfg),
                              0.5, setpoint=lambda t: (300.0, 450.0)).path
    rrd = tmp_path / "report" / "run.rrd"
    rrd.parent.mkdir()
    assert main([str(bag), str(rrd), "lumped", "2000"]) == 0
    assert rrd.is_file() and not partial_path(rrd).exists()
    rows = entity_rows(rrd)[0]
    assert rows["probes/D1_x"] == 0.5 * 2000             # every 10th of 20 kHz
    assert main([str(bag)]) == 2                          # usage


def test_a_failed_conversion_leaves_no_partial_file(tmp_path):
    rrd = tmp_path / "run.rrd"
    with pytest.raises(Exception):                       # noqa: B017 -- not a bag
        main([str(tmp_path / "missing"), str(rrd), "lumped", "1000"])
    assert not rrd.exists() and not partial_path(rrd).exists()
    assert np.isfinite(waveform_rate_hz(1e5))
