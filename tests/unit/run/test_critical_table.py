"""The critical-speed table of `rig run`: one row per probe plane, the mode named, the
sweep-corrected speed as `measured_rpm` with the raw run-up peak beside it."""

import numpy as np
import pytest

from rig_nodes.model import build_lumped, default_unbalances, load_rotor_config
from rig_nodes.run.report import (
    compare,
    critical_table_markdown,
    critical_table_text,
    group_by_plane,
    model_predictions,
    steady_state_peaks,
)


@pytest.fixture(scope="module")
def comparisons():
    cfg = load_rotor_config()
    system = build_lumped(cfg)
    predictions = model_predictions(system, 6000, ratio=1.5)
    peaks = steady_state_peaks(system, default_unbalances(cfg), np.linspace(100, 6600, 3000),
                               ratio=1.5)
    measured = [
        {"order": "1xLP", "probe": "D1_x", "rpm": 3538.3, "steady_state_rpm": 3521.8,
         "steady_state_rpm_std": 0.03, "amplification_factor": 18.1},
        {"order": "1xLP", "probe": "D1_y", "rpm": 3538.2, "steady_state_rpm": 3521.8,
         "steady_state_rpm_std": 0.03, "amplification_factor": 18.1},
        {"order": "1xLP", "probe": "D3_x", "rpm": 4528.2, "steady_state_rpm": None,
         "amplification_factor": 14.8},
        {"order": "1xLP", "probe": "D3_y", "rpm": 4528.4, "steady_state_rpm": None,
         "amplification_factor": 14.8},
    ]
    return compare(measured, predictions, peaks)


def test_measured_is_the_steady_state_estimate_and_the_raw_peak_is_kept(comparisons):
    d = comparisons[0].to_dict()
    assert d["measured_rpm"] == 3521.8 and d["runup_peak_rpm"] == 3538.3
    assert d["measured_method"] == "sweep-corrected" and d["measured_rpm_std"] == 0.03
    assert d["error_vs_model_peak_pct"] == pytest.approx(100 * (3521.8 / 3521.2 - 1), abs=0.01)
    assert d["runup_peak_error_vs_model_peak_pct"] > 0.4
    fallback = comparisons[2].to_dict()                 # no estimate: the raw peak stands
    assert fallback["measured_rpm"] == 4528.2 and fallback["measured_method"] == "run-up peak"


def test_x_and_y_of_a_probe_are_one_row_with_the_mode(comparisons):
    rows = group_by_plane(comparisons)
    assert [[c.probe for c in g] for g in rows] == [["D1_x", "D1_y"], ["D3_x", "D3_y"]]
    md = critical_table_markdown(comparisons)
    assert len(md) == 2 + 2
    assert "| 1xLP | D1 | LPT bending + HP translation | 3521.8 |" in md[2]
    assert "4528.2 / 4528.4" in md[3]                    # x and y differ: both shown
    text = critical_table_text(comparisons)
    assert len(text) == 3 and "LPT bending + HP pitch" in text[2]
