"""The `rig run` report: model predictions paired with measured critical speeds."""

import numpy as np
import pytest

from rig_nodes.cli import main
from rig_nodes.model import build_lumped, default_unbalances, load_rotor_config
from rig_nodes.run.report import compare, model_predictions, steady_state_peaks


@pytest.fixture(scope="module")
def model():
    cfg = load_rotor_config()
    system = build_lumped(cfg)
    lp = np.linspace(100, 6600, 3000)
    return (model_predictions(system, 6000, ratio=1.5),
            steady_state_peaks(system, default_unbalances(cfg), lp, ratio=1.5))


def test_steady_state_peaks_sit_at_the_forward_crossings(model):
    """With 2.7 % damping every probe's 1× response peaks within the half-power band
    (±ζ ≈ ±1.4 % here, by the AF of ~18) of the Campbell crossing of its line."""
    predictions, peaks = model
    lp_crit = [c.lp_rpm for c in predictions.critical("LP", "forward")[:2]]
    hp_crit = [c.hp_rpm for c in predictions.critical("HP", "forward")[:2]]
    for (order, probe), speeds in peaks.items():
        for crit in (lp_crit if order == "1xLP" else hp_crit):
            nearest = speeds[np.argmin(np.abs(speeds - crit))]
            assert nearest == pytest.approx(crit, rel=0.014), (order, probe, crit)


def test_compare_pairs_each_measurement_with_its_own_line(model):
    predictions, peaks = model
    measured = [{"order": "1xLP", "probe": "D3_x", "rpm": 3560.0, "amplification_factor": 17.0},
                {"order": "1xLP", "probe": "D3_x", "rpm": 4530.0, "amplification_factor": 15.0},
                {"order": "1xHP", "probe": "D4_y", "rpm": 3530.0, "amplification_factor": 18.0}]
    out = compare(measured, predictions, peaks)
    assert [round(c.predicted_rpm) for c in out] == [3528, 4524, 3510]
    assert out[0].error_pct == pytest.approx(100 * (3560 / out[0].predicted_rpm - 1))
    assert out[0].model_peak_rpm == pytest.approx(3543.6, abs=1.0)
    d = out[2].to_dict()
    assert {"order", "probe", "measured_rpm", "predicted_rpm", "model_peak_rpm"} <= set(d)
    assert out[2].mode == "LPT bending + HP translation"


@pytest.mark.parametrize("argv,msg", [
    (["run", "--schedule", "no_such_schedule"], "no_such_schedule"),
    (["run", "--duration", "-1"], "--duration = -1.0"),
    (["run", "--model", "beam"], "model = 'beam'"),
    (["run", "--domain-id", "300"], "--domain-id = 300"),
])
def test_bad_run_requests_fail_before_anything_starts(capsys, argv, msg, tmp_path):
    assert main([*argv, "--output", str(tmp_path / "r")]) == 2
    assert msg in capsys.readouterr().err
