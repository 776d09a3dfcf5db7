"""Done-when of issue 13, per kind: a run through the first critical speed with the
fault's defaults shows its signature in the bag analysis (`rig analyze`'s
`analyze_bag`, its `peak_response`), against the same run without the fault.

The run: the drive brings LP to 2800 r/min (500 r/min/s), then a ramp through the
first critical (3528 r/min, Table 1) to 4000 r/min at 150 r/min/s; HP at 1.5 x LP."""

import pytest

from rig_nodes.analysis.bag_analysis import analyze_bag
from rig_nodes.faults import parse_fault
from rig_nodes.run.offline import SimulateRequest, simulate

RUNUP = """name: through_first_critical
lp: {start: 2800, segments: [{kind: hold, duration: 6}, {kind: ramp, to: 4000, rate: 150}]}
hp: {ratio: 1.5}
"""
ORDERS = ["1xLP", "1xHP", "2xLP"]


def peaks(tmp_path, name, fault=None) -> dict[str, float]:
    schedule = tmp_path / "through_first_critical.yaml"
    schedule.write_text(RUNUP)
    result = simulate(SimulateRequest(schedule=str(schedule), bag_dir=tmp_path / name,
                                      faults=[parse_fault(fault)] if fault else []))
    analysis = analyze_bag(result.bag, None, orders=ORDERS).to_dict()
    if fault:
        assert [f["kind"] for f in analysis["faults"]] == [fault.split(":")[0]]
    return {k: v["max_amplitude_0pk_um"] for k, v in analysis["peak_response"].items()}


@pytest.fixture(scope="module")
def healthy(tmp_path_factory):
    return peaks(tmp_path_factory.mktemp("healthy"), "healthy")


#: The healthy rotor has no 2x or 3x: the analysis reports 0 where every estimate is
#: below its noise threshold (probe noise 0.05 um RMS). Ratios are taken against this
#: floor, a fifth of that noise, when the healthy peak is lower.
FLOOR_UM = 0.01


def ratio(faulty, healthy, order, probes=("D1", "D2", "D3", "D4")) -> float:
    """The largest faulty/healthy ratio of an order's peak over the probes."""
    return max(faulty[f"{order} {p}_{a}"] / max(healthy[f"{order} {p}_{a}"], FLOOR_UM)
               for p in probes for a in "xy")


def test_misalignment_2x(tmp_path, healthy):
    faulty = peaks(tmp_path, "mis", "coupling_misalignment")
    assert min(faulty[k] / max(healthy[k], FLOOR_UM) for k in healthy
               if k.startswith("2xLP")) >= 10


def test_rub_super_harmonics(tmp_path, healthy):
    faulty = peaks(tmp_path, "rub", "rub")
    # 2xLP: 3xLP coincides with 2xHP at the ratio 1.5, so it would not tell rub alone
    assert ratio(faulty, healthy, "2xLP", ("D2",)) >= 10


def test_looseness_harmonics(tmp_path, healthy):
    """The loose fan support's motion is chaotic (docs/faults.md): its envelopes wander, so
    the close-order error bound flags nearly every 2xLP estimate (ORDERS_TOO_CLOSE) and
    `peak_response`, which takes unflagged estimates only, reports none. The line is
    there all the same: the largest 2xLP estimate, flagged or not, against the healthy
    rotor's unflagged peak."""
    schedule = tmp_path / "through_first_critical.yaml"
    schedule.write_text(RUNUP)
    result = simulate(SimulateRequest(schedule=str(schedule), bag_dir=tmp_path / "loose",
                                      faults=[parse_fault("support_looseness")]))
    tracked = analyze_bag(result.bag, None, orders=ORDERS).result
    k = [o.name for o in tracked.orders].index("2xLP")
    largest = float(tracked.amplitude_0pk[:, k, :].max())
    assert largest >= 10 * max(max(v for key, v in healthy.items() if key.startswith("2xLP")),
                               FLOOR_UM)


def test_unbalance_change_1x(tmp_path, healthy):
    faulty = peaks(tmp_path, "blade", "unbalance_change")        # 100 g mm on D1 from t = 0
    assert ratio(faulty, healthy, "1xLP", ("D1",)) > 1.05
    assert max(faulty[k] / healthy[k] for k in healthy if k.startswith("1xHP")) < 1.01


def test_intershaft_bearing_harmonics(tmp_path, healthy):
    """The ball set's nonlinearity mixes the unbalance responses: 2xLP (with HP = 1.5 LP
    also 1xHP - 1xLP = 0.5xLP, 1xLP + 1xHP = 2.5xLP) where the linear rotor has none."""
    faulty = peaks(tmp_path, "b4", "intershaft_bearing")
    assert ratio(faulty, healthy, "2xLP") >= 10


def test_crack_2x(tmp_path, healthy):
    """The breathing crack in the coupling: 2xLP on the LP rotor's and the HP rotor's
    probes (D1 sits beyond the stiff B1 support and sees little)."""
    faulty = peaks(tmp_path, "crack", "crack")
    for probe in ("D2", "D3", "D4"):
        assert ratio(faulty, healthy, "2xLP", (probe,)) >= 10, probe
