"""`--model fe` on the model commands: the same JSON contracts as the lumped model."""

import json

import pytest

from rig_nodes.cli import main


def run_json(capsys, *argv):
    assert main([*argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_modal_fe(capsys):
    data = run_json(capsys, "modal", "--model", "fe", "--lp-rpm", "3000", "--modes", "6")
    assert data["model"] == "fe" and len(data["modes"]) == 6
    assert data["hp_rpm"] == pytest.approx(4500.0)
    assert {"frequency_hz", "whirl", "character"} <= set(data["modes"][0])


def test_campbell_fe_critical_speeds_near_table_1(capsys):
    data = run_json(capsys, "campbell", "--model", "fe", "--speeds", "60")
    assert data["model"] == "fe"
    fwd = [c for c in data["critical_speeds"] if c["excitation"] == "LP" and c["whirl"] == "forward"]
    # Table 1 (3528, 4524 r/min) is the lumped model's; the FE is within 5 %.
    assert [c["mode"] for c in fwd[:2]] == ["LPT bending + HP translation", "LPT bending + HP pitch"]
    for c, table in zip(fwd[:2], (3528.0, 4524.0)):
        assert c["rpm"] == pytest.approx(table, rel=0.05)
        assert c["frequency_hz"] == pytest.approx(c["rpm"] / 60, rel=1e-6)


def test_unbalance_fe_uses_the_lumped_probe_names(capsys):
    fe = run_json(capsys, "unbalance", "--model", "fe", "--speeds", "30")
    lumped = run_json(capsys, "unbalance", "--speeds", "30")
    assert fe["model"] == "fe"
    assert set(fe["probes_um"]["1xLP"]) == set(lumped["probes_um"]["1xLP"])
    assert set(fe["bearing_forces_N"]["1xLP"]) == set(lumped["bearing_forces_N"]["1xLP"])
    peak = max(fe["probes_um"]["1xLP"]["D2_x"]["amplitude_0pk"])
    assert peak > 1.0                                      # um 0-pk, a real response
