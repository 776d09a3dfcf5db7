"""`rig analyze --orders` beyond 1x/2x and `--spectrum`, as the operator runs them
(separate processes): bad orders are one line naming the value and what is allowed (exit
2, before any work), coinciding orders are named in the JSON and the warnings, and the
spectrum summary lists the main lines with their whirl direction."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from rig_nodes.model import build_lumped, default_unbalances, load_rotor_config
from rig_nodes.paths import CONFIG_DIR
from rig_nodes.schedule import load_schedule
from rig_nodes.sim.config import PARAMS as SIM_PARAMS
from rig_nodes.testing.sim_bag import write_simulated_bag
from rig_nodes.validation import load_yaml

RIG = str(Path(sys.executable).parent / "rig")


@pytest.fixture(scope="module")
def runup_bag(tmp_path_factory) -> Path:
    """12 s of the default run-up (HP = 1.5 x LP) at 5 kHz, as the simulator records it."""
    params = load_yaml(CONFIG_DIR / "simulator.yaml")["/**"]["ros__parameters"]
    params = {k: v for k, v in params.items() if k in SIM_PARAMS}
    params.update(sample_rate_hz=5000.0, block_size=500)
    cfg = load_rotor_config()
    path = tmp_path_factory.mktemp("bags") / "runup"
    write_simulated_bag(path, build_lumped(cfg), list(default_unbalances(cfg)), 12.0,
                        sim_params=params, setpoint=load_schedule("runup").setpoint)
    return path


def rig(*args, timeout=300):
    return subprocess.run([RIG, *map(str, args)], capture_output=True, text=True,
                          timeout=timeout)


BAD_ORDERS = [
    ("0.333xLP", "orders[1] = '0.333xLP': denominator 1000 above 16 (write 1/3"),
    ("65xHP", "orders[1] = '65xHP': numerator 65 above 64"),
    ("1.5xLP+1xHP", "coefficient 1.5 of a combination must be an integer"),
    ("1xLP+1xLP", "shaft LP twice"),
    ("0xHP", "coefficient 0"),
    ("1xQP", "unknown shaft 'QP'"),
    ("1xLP-1xHP", "order 1xLP-1xHP is the line of 1xHP-1xLP"),
    ("3/0xLP", "division by zero"),
]


def check_one_line(stderr: str, says: str) -> None:
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in stderr, stderr
    assert lines[0].startswith("rig analyze: error: ") and says in lines[0], lines[0]
    assert "must be" in lines[0] or "each order once" in lines[0]


@pytest.mark.parametrize("order, says", BAD_ORDERS[:2])
def test_bad_orders_are_one_line_and_exit_2(runup_bag, tmp_path, order, says):
    """As a process: exit 2, one line, no report written (refused before any work)."""
    p = rig("analyze", runup_bag, "-o", tmp_path / "rep", "--orders", "1xHP-1xLP", order)
    assert p.returncode == 2, p.stderr
    check_one_line(p.stderr, says)
    assert not (tmp_path / "rep").exists()


@pytest.mark.parametrize("order, says", BAD_ORDERS)
def test_the_bad_order_corpus_in_process(runup_bag, tmp_path, capsys, order, says):
    """The whole corpus through the same entry point in this process (fast)."""
    from rig_nodes.cli import main
    assert main(["analyze", str(runup_bag), "-o", str(tmp_path / "rep"), "--orders",
                 "1xHP-1xLP", order]) == 2
    check_one_line(capsys.readouterr().err, says)
    assert not (tmp_path / "rep").exists()


def test_too_many_orders_and_a_bad_spectrum_window_are_refused(runup_bag, tmp_path):
    p = rig("analyze", runup_bag, "--orders", *[f"{n}xLP" for n in range(1, 18)])
    assert p.returncode == 2 and "17 orders; at most 16" in p.stderr
    p = rig("analyze", runup_bag, "-o", tmp_path / "rep", "--spectrum-window", "0")
    assert p.returncode == 2 and "spectrum_window_s = 0.0" in p.stderr, p.stderr


def test_coinciding_orders_and_the_spectrum_in_the_json(runup_bag, tmp_path):
    out = tmp_path / "rep"
    p = rig("analyze", runup_bag, "-o", out, "--json", "--spectrum", "--orders", "1xLP",
            "1xHP", "0.5xLP", "1xHP-1xLP", "2xLP+1xHP")
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["tracking"]["orders"] == ["1xLP", "1xHP", "0.5xLP", "1xHP-1xLP", "2xLP+1xHP"]
    (pair,) = d["coincident_orders"]                 # exactly the one pair of this law
    assert pair["orders"] == ["0.5xLP", "1xHP-1xLP"] and pair["tracked_as"] == "0.5xLP"
    assert pair["hp_lp_ratio"] == pytest.approx(1.5, rel=1e-3)
    # from when 0.5xLP is above the minimum order frequency (the spin-up from rest) on
    assert pair["fraction_of_estimates"] > 0.6 and pair["to_s"] > 11.9
    assert any("0.5xLP and 1xHP-1xLP coincide" in w for w in d["warnings"])
    assert "coincide" in p.stderr
    spec = d["spectrum"]
    assert spec["resolution_hz"] == 1.0 and set(spec["stations"]) == {"D1", "D2", "D3", "D4"}
    for station, s in spec["stations"].items():
        top = s["lines"][0]
        # an unbalance response whirls forward; its strongest line is a 1x line
        assert top["direction"] == "forward" and top["amplitude_0pk_um"] > 0.02
        assert {"1xLP", "1xHP"} & set(top["orders"]), (station, top)
        assert top["amplitude_pkpk_um"] == pytest.approx(2 * top["amplitude_0pk_um"])
    assert {f"waterfall_{s}.png" for s in spec["stations"]} <= set(d["files"].values())
    # the peak response of every tracked order, not only the 1x ones
    assert {k.split()[0] for k in d["peak_response"]} == set(d["tracking"]["orders"])
    assert all((out / f"waterfall_{s}.png").stat().st_size > 10_000 for s in spec["stations"])
