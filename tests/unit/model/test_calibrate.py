"""`rig calibrate` as a feature: recover Table 1 from a detuned rotor."""

import pytest

from rig_nodes.errors import RigError
from rig_nodes.model.calibrate import TABLE1_RPM, calibrate, forward_lp_criticals, scaled
from rig_nodes.model.config import load_rotor_config
from rig_nodes.paths import DEFAULT_ROTOR_CONFIG


def test_detuned_rotor_is_brought_back_to_table1(tmp_path):
    base = load_rotor_config()
    detuned = scaled(base, {"B3": 1.3, "B4": 0.8})
    assert forward_lp_criticals(detuned, 7000)[0] > 3528 * 1.02
    result = calibrate(detuned, TABLE1_RPM, ("B3", "B4"))
    assert result.achieved_rpm == pytest.approx(TABLE1_RPM, rel=1e-6)
    # Two targets, two parameters: the solution is the inverse of the detuning.
    assert result.factors["B3"] == pytest.approx(1 / 1.3, rel=1e-4)
    assert result.factors["B4"] == pytest.approx(1 / 0.8, rel=1e-4)
    out = tmp_path / "calibrated.yaml"
    result.write(DEFAULT_ROTOR_CONFIG, out)
    reloaded = load_rotor_config(out)
    assert reloaded.supports["B3"].ky == pytest.approx(result.config.supports["B3"].ky, rel=1e-5)
    assert forward_lp_criticals(reloaded, 7000)[:2] == pytest.approx(TABLE1_RPM, rel=1e-5)


def test_other_targets_and_parameters():
    result = calibrate(load_rotor_config(), (3300.0, 4300.0), ("B3", "hp_shaft"))
    assert result.achieved_rpm == pytest.approx((3300.0, 4300.0), rel=1e-6)


@pytest.mark.parametrize("targets,params,msg", [
    ((3528.0,), ("B9",), "param = 'B9': allowed"),
    ((4524.0, 3528.0), ("B3", "B4"), "must be ascending"),
    ((-1.0,), ("B3",), "must be positive finite"),
    ((3000.0, 4000.0), ("B3",), "need at least one distinct parameter per target"),
])
def test_bad_calibration_requests(targets, params, msg):
    with pytest.raises(RigError, match=msg):
        calibrate(load_rotor_config(), targets, params)
