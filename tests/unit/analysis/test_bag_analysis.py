"""Offline analysis of a recorded run: bag -> tracker -> critical speeds -> report.

The bags are written here from a simulated run-up (tests/support/rotor_runs.py:
LP 2000 -> 5100 r/min at 100 r/min/s, HP = 1.5 LP, 5 kHz) the way the rig
records it: SampleBlocks of 500 samples serialized by the simulator's CDR
encoder, keyphasor events and the speed node's schedule state by rclpy.

The model-level accuracy of the tracker on this run is established in
test_analyzer_on_simulator.py; here the bag path must reproduce the direct
in-memory analysis exactly (bit for bit: the bag is a lossless carrier), and
degrade as documented when the bag is cut, blocks are missing, or only the
keyphasor gives the shaft angles.
"""

from __future__ import annotations

import json
import math
import shutil
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from rclpy.serialization import serialize_message
from rig_interfaces.msg import KeyphasorEvents, ScheduleState

from rig_nodes.analysis import Quality, find_critical_speeds, track_orders
from rig_nodes.analysis.bag_analysis import analyze_bag
from rig_nodes.analysis.bag_record import BagAnalysisWarning
from rig_nodes.analysis.block_pairing import BlockPair, BlockPairer, Loss
from rig_nodes.analysis.bode import separation_margin_pct
from rig_nodes.analysis.decimation import OVERSAMPLING
from rig_nodes.bag import BagDamageWarning, BagWriter
from rig_nodes.cli import main as rig_main
from rig_nodes.errors import RigError
from rig_nodes.model import RAD_S_PER_RPM
from rig_nodes.msgs import SampleBlockData, SampleBlockEncoder
from rig_nodes.paths import CONFIG_DIR
from rig_nodes.schedule import load_schedule
from rig_nodes.sim import SHAFT_CHANNELS, SHAFT_UNITS
from rig_nodes.sim.config import PARAMS as SIM_PARAMS
from rig_nodes.testing.sim_bag import write_simulated_bag
from rig_nodes.validation import load_yaml

from rotor_runs import rotor, steady_state, steady_state_peaks, sweep

BLOCK = 500
ORDERS = ("1xLP", "1xHP", "2xLP", "2xHP")
SAMPLE_BLOCK = "rig_interfaces/msg/SampleBlock"


@pytest.fixture(scope="module")
def run():
    return sweep(2000.0, 5100.0, 100.0)


def stamp_ns(i: int, fs: float) -> int:
    return int(round(i / fs * 1e9))


def keyphasor_messages(run, i0: int, i1: int, sequence: dict):
    out = []
    t0, t1 = i0 / run.fs_hz, i1 / run.fs_hz
    for shaft, (first, times) in run.keyphasor.items():
        sel = np.nonzero((times >= t0) & (times < t1))[0]
        if not len(sel):
            continue
        msg = KeyphasorEvents(sequence=sequence[shaft], shaft=shaft,
                              first_revolution=int(first + sel[0]), times=times[sel].tolist())
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns(i0, run.fs_hz), 10**9)
        sequence[shaft] += 1
        out.append(serialize_message(msg))
    return out


def write_run_bag(path: Path, run, *, shaft=True, keyphasor=False, schedule="runup",
                  drop=None) -> Path:
    """The run as the recorder stores it; `drop`: {topic: {sequence numbers not written}}."""
    drop = drop or {}
    probes = SampleBlockEncoder("simulator", run.probe_names, ["um"] * len(run.probe_names))
    shafts = SampleBlockEncoder("simulator", SHAFT_CHANNELS, SHAFT_UNITS)
    kp_seq = {"lp": 0, "hp": 0}
    with BagWriter(path) as bag:
        ids = {"/rig/probes": bag.add_topic("/rig/probes", SAMPLE_BLOCK)}
        if shaft:
            ids["/rig/shaft_block"] = bag.add_topic("/rig/shaft_block", SAMPLE_BLOCK)
        if keyphasor:
            ids["/rig/keyphasor"] = bag.add_topic("/rig/keyphasor",
                                                  "rig_interfaces/msg/KeyphasorEvents")
        if schedule is not None:
            ids["/rig/schedule_state"] = bag.add_topic("/rig/schedule_state",
                                                       "rig_interfaces/msg/ScheduleState")
            state = ScheduleState(schedule=schedule, state="running")
            bag.write(ids["/rig/schedule_state"], serialize_message(state), 1)
        for seq, i0 in enumerate(range(0, len(run.times), BLOCK)):
            i1 = min(i0 + BLOCK, len(run.times))
            t_ns = stamp_ns(i0, run.fs_hz)
            sec, nsec = divmod(t_ns, 10**9)
            log = t_ns + 1_000_000                       # received 1 ms after the stamp
            payload = {"/rig/probes": lambda: probes.encode(sec, nsec, seq, 1 / run.fs_hz,
                                                            run.probes_um[i0:i1]),
                       "/rig/shaft_block": lambda: shafts.encode(sec, nsec, seq, 1 / run.fs_hz,
                                                                 run.shaft[i0:i1])}
            for topic, make in payload.items():
                if topic in ids and seq not in drop.get(topic, ()):
                    bag.write(ids[topic], make(), log)
            if keyphasor:
                for raw in keyphasor_messages(run, i0, i1, kp_seq):
                    bag.write(ids["/rig/keyphasor"], raw, log + 10)
    return path


def direct_analysis(run, n=None):
    """What the bag analysis must reproduce: the tracker on the in-memory samples, its
    ORDERS_TOO_CLOSE from the close-order error bound (error_bound.py)."""
    from rig_nodes.analysis.error_bound import reflag_close_orders
    n = n or len(run.times)
    res = track_orders(run.probes_um[:n], {k: v[:n] for k, v in run.angles.items()},
                       run.fs_hz, ORDERS, channel_names=run.probe_names)
    res = reflag_close_orders(res)[0]
    return res, find_critical_speeds(res)


@pytest.fixture(scope="module")
def full(run, tmp_path_factory):
    root = tmp_path_factory.mktemp("bag_analysis")
    bag = write_run_bag(root / "runup_bag", run)
    with warnings.catch_warnings():
        warnings.simplefilter("error")               # a complete bag warns about nothing
        analysis = analyze_bag(bag, root / "report")
    return bag, root / "report", analysis


# -- pairing --------------------------------------------------------------------------------
def block(seq: int, n: int = 4, t_ns: int | None = None, channels=("a",)):
    data = np.full((n, len(channels)), float(seq))
    return SampleBlockData(seq * n * 1_000_000 if t_ns is None else t_ns, "", seq, 1e-3,
                           tuple(channels), ("um",) * len(channels), data)


def test_pairer_joins_the_same_samples_and_counts_losses_per_topic():
    p = BlockPairer()
    out = []
    for seq in range(6):                              # shaft runs two blocks ahead
        if seq != 3:
            out += p.add("shaft", block(seq))
        if seq >= 2 and seq - 2 != 1:
            out += p.add("probes", block(seq - 2))
    out += p.add("probes", block(4)) + p.add("probes", block(5))
    assert [pair.sequence for pair in out] == [0, 2, 4, 5]
    assert all(pair.probes.stamp_ns == pair.shaft.stamp_ns for pair in out)
    assert p.lost == {"probes": 1, "shaft": 1}
    assert p.take_losses() == [Loss("shaft", 3, 1), Loss("probes", 1, 1)] and not p.take_losses()
    assert p.unpaired == {"probes": 1, "shaft": 1}   # probes 3 and shaft 1 lost partners
    assert p.unexplained_unpaired() == 0            # ... because of the losses: no news
    assert p.add("probes", block(5)) == [] and p.duplicates == 1        # replay overlap
    out = p.add("probes", block(0, t_ns=0)) + p.add("shaft", block(0, t_ns=0))
    assert p.restarts == 1 and [pair.sequence for pair in out] == [0]    # publisher restarted
    with pytest.raises(RigError, match="must cover the same samples"):
        p.add("probes", block(1)) + p.add("shaft", block(1, n=5))
    assert block(2).n_samples == 4 and BlockPair(block(0), block(0)).t0 == 0.0


# -- the report -----------------------------------------------------------------------------
def test_bag_analysis_reproduces_the_direct_analysis_exactly(run, full):
    _, _, analysis = full
    res, criticals = direct_analysis(run)
    assert np.array_equal(analysis.result.amplitude, res.amplitude)
    assert np.array_equal(analysis.result.quality, res.quality)
    key = lambda c: (c.order, c.probe, c.rpm, c.amplification_factor,  # noqa: E731
                     c.peak_amplitude_0pk, c.phase_change_deg, c.flags)
    assert [key(c) for c in analysis.critical_speeds] == [key(c) for c in criticals]
    assert analysis.record.angle_source == "shaft_block"
    assert analysis.record.lost_blocks == {"/rig/probes": 0, "/rig/shaft_block": 0}


def test_summary_json_contract(full):
    bag, out, analysis = full
    data = json.loads((out / "summary.json").read_text())
    assert data == json.loads(json.dumps(analysis.to_dict()))
    conv = data["conventions"]
    assert "0-pk" in conv["amplitude"] and "pk-pk" in conv["amplitude"]
    assert "Bently" in conv["phase_lag_deg"] and "phi" in conv["math_phase_deg"]
    assert data["record"]["sample_rate_hz"] == 5000.0 and data["record"]["unit"] == "um"
    assert data["record"]["duration_s"] == pytest.approx(32.0)
    cs = data["critical_speeds"]
    # both Table 1 criticals on 1xLP at every probe (run-up peaks lie 0.3-0.6 % above the
    # model's steady state, test_analyzer_on_simulator.py) and the two 1xHP ones (HP
    # r/min; the second is too weakly peaked at D3 to pass the half-power criterion)
    bands = {"1xLP": [(3500, 3600), (4500, 4600)], "1xHP": [(3500, 3600), (4280, 4340)]}
    for order, expected in bands.items():
        for probe in data["record"]["channels"]:
            got = sorted(c["rpm"] for c in cs if c["order"] == order and c["probe"] == probe)
            want = expected if (order, probe[:2]) != ("1xHP", "D3") else expected[:1]
            assert len(got) == len(want) and all(lo < r < hi for r, (lo, hi) in zip(got, want))
    for c in cs:
        assert {"rpm", "order", "probe", "amplification_factor", "peak_amplitude_0pk_um",
                "peak_amplitude_pkpk_um", "unit", "phase_change_deg", "flag_names",
                "separation_margin_pct", "required_margin_pct", "margin_ok",
                "speed_rate_rpm_per_s", "half_power_rpm", "shaft"} <= set(c)
        assert c["probe"] in data["record"]["channels"]
        assert c["peak_amplitude_pkpk_um"] == pytest.approx(2 * c["peak_amplitude_0pk_um"])
        assert 5.0 < c["amplification_factor"] < 50.0 and c["phase_change_deg"] > 45.0
        assert c["speed_rate_rpm_per_s"] == pytest.approx(100.0 * (1.5 if c["shaft"] == "hp"
                                                                   else 1.0), rel=0.02)
    # the operating range comes from the recorded schedule (runup dwells at 300 and 6000
    # r/min LP, 450 and 9000 HP): every critical is inside it, with a negative margin
    assert data["operating_range_rpm"] == {"lp": [300.0, 6000.0], "hp": [450.0, 9000.0]}
    assert data["operating_range_source"].startswith("recorded schedule 'runup'")
    for c in cs:
        lo, hi = data["operating_range_rpm"][c["shaft"]]
        assert c["separation_margin_pct"] == pytest.approx(separation_margin_pct(c["rpm"],
                                                                                 (lo, hi))[0])
        assert c["separation_margin_pct"] < 0 and c["margin_ok"] is False
    for key, name in data["files"].items():
        path = out / name
        assert path.stat().st_size > 1000, key
    assert {"bode_1xLP", "bode_1xHP", "polar_1xLP", "polar_1xHP", "orbits", "order_map",
            "bode_table", "summary"} == set(data["files"])
    rows = (out / "bode.csv").read_text().splitlines()
    assert rows[0].startswith("time_s,order,probe,speed_rpm,amplitude_0pk_um,amplitude_pkpk_um")
    assert len(rows) - 1 == pytest.approx(2 * 8 * 20 * 32, rel=0.02)   # 20 Hz, 2 orders, 8 probes


def test_truncated_bag_is_analysed_up_to_the_damage(run, full, tmp_path):
    bag, _, _ = full
    cut = tmp_path / "cut"
    shutil.copytree(bag, cut)
    (cut / "metadata.yaml").unlink()                  # a killed recorder writes none
    mcap = next(cut.glob("*.mcap"))
    data = mcap.read_bytes()
    mcap.write_bytes(data[:int(0.6 * len(data))])
    with pytest.warns(BagDamageWarning):
        analysis = analyze_bag(cut, plots=False)
    assert any("damaged" in w for w in analysis.warnings)
    rec = analysis.record
    assert not rec.bag_complete and len(rec.segments) == 1
    assert 0.5 * 32 < rec.duration_s < 0.65 * 32
    # exactly the direct analysis of the samples that survived
    res, _ = direct_analysis(run, rec.n_samples)
    assert np.array_equal(analysis.result.amplitude, res.amplitude)
    # the run reached ~3900 r/min LP: the first 1xLP critical is there, the second not
    lp = [c.rpm for c in analysis.critical_speeds if c.order == "1xLP"]
    assert lp and all(3450 < r < 3600 for r in lp)


def test_dropped_blocks_split_the_record_and_are_flagged(run, tmp_path):
    bag = write_run_bag(tmp_path / "gappy", run, schedule=None,
                        drop={"/rig/probes": {100, 101}, "/rig/shaft_block": {200}})
    with pytest.warns(BagAnalysisWarning, match="blocks missing"):
        analysis = analyze_bag(bag, plots=False, operating_range_rpm={"lp": (1000, 6000)})
    rec = analysis.record
    assert rec.lost_blocks == {"/rig/probes": 2, "/rig/shaft_block": 1}
    assert len(rec.segments) == 3
    assert rec.gaps == [pytest.approx((10.0, 10.2)), pytest.approx((20.0, 20.1))]
    res = analysis.result
    dropped = (res.quality & Quality.DROPPED_INPUT).any(axis=(1, 2))
    settle = 1.0 / res.bandwidth_hz
    for a, b in rec.gaps:
        near = ((res.times > a - settle) & (res.times <= a)) | \
            ((res.times >= b) & (res.times < b + settle))
        assert dropped[near].all()
    far = np.all([(res.times < a - settle) | (res.times > b + settle) for a, b in rec.gaps],
                 axis=0)
    assert not dropped[far].any()
    # outside the flagged windows the estimates are those of the complete record
    full_res, _ = direct_analysis(run)
    sample = lambda t: np.round(t * run.fs_hz).astype(int)  # noqa: E731
    idx = np.searchsorted(sample(full_res.times), sample(res.times[far]))
    assert np.array_equal(sample(full_res.times[idx]), sample(res.times[far]))
    k = res.order_index("1xLP")
    rel = np.abs(res.amplitude[far, k] - full_res.amplitude[idx, k]) \
        / np.abs(full_res.amplitude[idx, k])
    assert np.max(rel[np.abs(full_res.amplitude[idx, k]) > 2.5]) < 1e-4
    assert analysis.operating_range_source == "given"
    assert analysis.critical_speeds and all(c.separation_margin_pct is not None
                                            for c in analysis.critical_speeds
                                            if c.order == "1xLP")


def test_keyphasor_only_bag_gives_the_same_critical_speeds(run, full, tmp_path):
    bag = write_run_bag(tmp_path / "kp", run, shaft=False, keyphasor=True)
    analysis = analyze_bag(bag, plots=False)
    assert analysis.record.angle_source == "keyphasor"
    ref = {(c.order, c.probe, round(c.rpm, -2)): c for c in full[2].critical_speeds}
    assert len(analysis.critical_speeds) == len(ref)
    # the keyphasor angle (cubic spline through the events) is exact for the piecewise
    # constant acceleration of the run: the estimates agree to ~1e-7
    for c in analysis.critical_speeds:
        r = ref[(c.order, c.probe, round(c.rpm, -2))]
        assert c.rpm == pytest.approx(r.rpm, rel=1e-6)
        assert c.peak_amplitude_0pk == pytest.approx(r.peak_amplitude_0pk, rel=1e-5)
        assert c.phase_change_deg == pytest.approx(r.phase_change_deg, abs=1e-3)
    a, b = analysis.result, full[2].result
    ok = (b.quality == 0) & (np.abs(b.amplitude) > 2.5)
    assert np.abs(a.amplitude - b.amplitude)[ok].max() < 1e-5 * np.abs(b.amplitude)[ok].min()


# -- bad input, and the command line ------------------------------------------------------------
def test_bad_bags_are_named(tmp_path, run):
    with pytest.raises(RigError, match="no such directory"):
        analyze_bag(tmp_path / "nothing")
    with BagWriter(tmp_path / "chatter") as bag:
        bag.add_topic("/chatter", "std_msgs/msg/String")
    with pytest.raises(RigError, match=r"no /rig/probes topic .*topics in the bag: /chatter"):
        analyze_bag(tmp_path / "chatter")
    write_run_bag(tmp_path / "no_angles", sweep(2000.0, 2100.0), shaft=False, schedule=None)
    with pytest.raises(RigError, match="no shaft angles: needs /rig/shaft_block"):
        analyze_bag(tmp_path / "no_angles")
    with pytest.raises(RigError, match=r"operating_range_rpm\[1\]"):
        analyze_bag(tmp_path / "no_angles", operating_range_rpm=(1000, float("nan")))


def test_rig_analyze_prints_a_table_or_json_and_names_bad_input(full, tmp_path, capsys):
    bag, _, analysis = full
    out = tmp_path / "cli_report"
    assert rig_main(["analyze", str(bag), "-o", str(out), "--json", "--no-plots",
                     "--operating-range", "1000", "3000"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["operating_range_rpm"] == {"lp": [1000.0, 3000.0]}
    assert [c["rpm"] for c in data["critical_speeds"]] == \
        [c.rpm for c in analysis.critical_speeds]
    lp = [c for c in data["critical_speeds"] if c["order"] == "1xLP"]
    assert all(c["separation_margin_pct"] > 0 for c in lp)          # all above 3000 r/min
    assert (out / "summary.json").exists() and not (out / "bode_1xLP.png").exists()
    assert rig_main(["analyze", str(bag), "-o", str(out), "--no-plots"]) == 0
    table = capsys.readouterr().out
    assert "r/min" in table and "0-pk" in table and "pk-pk" in table and "1xHP" in table
    assert rig_main(["analyze", str(tmp_path / "missing")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("rig analyze: error: bag ")
    with BagWriter(tmp_path / "chatter") as other:
        other.add_topic("/chatter", "std_msgs/msg/String")
    assert rig_main(["analyze", str(tmp_path / "chatter"), "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no /rig/probes topic" in err[0]
    assert rig_main(["analyze", str(bag), "--bandwidth", "-1"]) == 2
    assert "--bandwidth" in capsys.readouterr().err


# -- short, steady, coast-down and damaged runs, default options ----------------------------
# Bags of the simulator as the rig runs it (config/simulator.yaml: from rest, drive limits
# 500 / 750 r/min/s, 0.05 um noise; 5 kHz to keep the tests quick), written by
# rig_nodes.testing.sim_bag.  Before the fix every one of them failed with "bandwidth_hz =
# 4.96: must be < 3.03 Hz": the automatic bandwidth (the spin-up's sqrt(25 Hz/s) = 5 Hz)
# did not fit the estimation rate of their low top speed.
SPIN_UP_SWEEP_HZ_PER_S = 2 * 750.0 / 60.0      # 2xHP at the HP drive's 750 r/min/s


def simulated_bag(path: Path, seconds: float, *, schedule: str | None = None,
                  hold_rpm: tuple[float, float] | None = None) -> Path:
    params = load_yaml(CONFIG_DIR / "simulator.yaml")["/**"]["ros__parameters"]
    params = {k: v for k, v in params.items() if k in SIM_PARAMS}
    params.update(sample_rate_hz=5000.0, block_size=500)
    if schedule is not None:
        setpoint = load_schedule(schedule).setpoint
    else:
        held = tuple(r * RAD_S_PER_RPM for r in hold_rpm)
        setpoint = lambda t: held                                   # noqa: E731
    system, unb = rotor()
    write_simulated_bag(path, system, list(unb), seconds, sim_params=params, setpoint=setpoint)
    return path


def cut_bag(bag: Path, dest: Path, fraction: float) -> Path:
    """The bag as a kill -9 of the recorder leaves it: no metadata, the MCAP cut short."""
    shutil.copytree(bag, dest)
    (dest / "metadata.yaml").unlink()
    mcap = next(dest.glob("*.mcap"))
    data = mcap.read_bytes()
    mcap.write_bytes(data[:int(fraction * len(data))])
    return dest


def quietly(fn, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fn(*args, **kwargs)


def settled_1x_against_the_model(res, min_um: float):
    """Per 1x order: (mean relative amplitude error, mean phase error deg, how many, worst
    single-estimate error in its own sigmas) of the unflagged estimates against the model's
    steady-state response at the tracked speeds, where the model gives >= min_um."""
    lp, hp = res.shaft_speed_rad_s["lp"], res.shaft_speed_rad_s["hp"]
    out = {}
    for order in ("1xLP", "1xHP"):
        k = res.order_index(order)
        want = steady_state(order, lp, hp)
        ok = (res.quality[:, k, :] == 0) & (np.abs(want) >= min_um)
        est = res.amplitude[:, k, :]
        rel = np.abs(est[ok]) / np.abs(want[ok]) - 1.0
        dphi = np.degrees(np.angle(est[ok] / want[ok]))
        worst = np.abs(est - want)[ok] / (np.sqrt(2.0) * res.amplitude_sigma[:, k, :][ok]
                                          + 0.01 * np.abs(want[ok]))
        out[order] = (float(np.mean(rel)) if ok.any() else np.nan,
                      float(np.mean(dphi)) if ok.any() else np.nan, int(ok.sum()),
                      float(worst.max()) if ok.any() else np.nan)
    return out


@pytest.mark.parametrize("seconds, cut", [(1.0, None), (5.0, None), (10.0, None), (5.0, 0.5)])
def test_short_runs_from_rest_are_analysed(tmp_path, seconds, cut):
    """``rig run --duration 5`` (and 1 s, 10 s, and a 5 s bag cut at 50 %): the default
    run-up schedule from rest.  The bandwidth is the sqrt rule's for the fast lines of the
    spin-up (4.1-5 Hz), the passband widened until it fits the estimation rate; nothing
    in the first seconds (LP <= 1100 r/min) is a critical speed."""
    bag = simulated_bag(tmp_path / "run", seconds, schedule="runup")
    if cut:
        bag = cut_bag(bag, tmp_path / "cut", cut)
    analysis = quietly(analyze_bag, bag, plots=False)
    res = analysis.result
    # the sqrt rule on the 99th percentile of the lines' sweep rates: set by the spin-up's
    # 2xLP (500 r/min/s: 16.7 Hz/s) or 2xHP (750 r/min/s: 25 Hz/s), whichever fills 1 %
    assert math.sqrt(2 * 500 / 60) * 0.98 < res.bandwidth_hz \
        < math.sqrt(SPIN_UP_SWEEP_HZ_PER_S) * 1.02
    assert res.bandwidth_hz < 0.02 * res.fs_estimation_hz
    assert res.meta["passband_hz"] * OVERSAMPLING <= res.fs_estimation_hz
    assert analysis.critical_speeds == []
    # the amplitude peaks of the spin-up and of its noise are reported as rejected, and why
    assert analysis.rejected_peaks and any("not taken as critical speeds" in w
                                           for w in analysis.warnings)
    assert all(c.reasons for c in analysis.rejected_peaks)
    for order, (_, _, n, worst) in settled_1x_against_the_model(res, 0.0).items():
        # where an estimate is unflagged it agrees with the model (1 % plus 1 sigma)
        assert n == 0 or worst <= 4.0, (order, n, worst)
    if seconds == 10.0:
        assert sum(v[2] for v in settled_1x_against_the_model(res, 0.0).values()) > 0


def test_a_dwell_at_constant_speed_gives_the_steady_state_response(tmp_path):
    """From rest to LP 1350 / HP 2025 r/min (2.7 s at the drive's limits) and 7.3 s there:
    the 1x amplitudes of the dwell are the model's steady-state unbalance response.  (The
    orders are 22.5, 33.75, 45 and 67.5 Hz: more than 2B = 10 Hz apart.)"""
    bag = simulated_bag(tmp_path / "dwell", 10.0, hold_rpm=(1350.0, 2025.0))
    analysis = quietly(analyze_bag, bag, plots=False)
    res = analysis.result
    assert analysis.critical_speeds == []
    dwell = res.times > 4.0                           # the drive and the rotor have settled
    assert np.allclose(res.speed_rpm[dwell][:, :2], [1350.0, 2025.0], rtol=1e-3)
    checks = settled_1x_against_the_model(replace(res, quality=np.where(
        dwell[:, None, None], res.quality, np.uint8(Quality.SETTLING))), 0.5)
    for order, (rel, dphi, n, worst) in checks.items():
        print(f"dwell {order}: {n} estimates, mean amplitude error {100 * rel:.3f} %, "
              f"phase {dphi:.3f} deg, worst {worst:.2f} x (sigma + 1 %)")
        assert n > 1000 and abs(rel) < 0.01 and abs(dphi) < 1.0 and worst <= 4.0


def test_one_second_at_constant_speed_is_enough(tmp_path):
    """1 s at LP 3000 / HP 4500 r/min from the steady state: the automatic bandwidth is
    4 / 1 s, so the middle half of the record is settled and equals the model."""
    run = sweep(3000.0, 3000.0)
    assert run.times[-1] == pytest.approx(1.0, abs=1e-3)
    analysis = quietly(analyze_bag, write_run_bag(tmp_path / "one_s", run, schedule=None),
                       plots=False)
    res = analysis.result
    assert res.bandwidth_hz == pytest.approx(4.0, rel=1e-3)
    assert analysis.critical_speeds == []
    for order, (rel, dphi, n, worst) in settled_1x_against_the_model(res, 2.5).items():
        print(f"1 s {order}: {n} estimates, mean amplitude error {100 * rel:.3f} %, "
              f"phase {dphi:.3f} deg")
        assert n > 100 and abs(rel) < 0.01 and abs(dphi) < 1.0 and worst <= 4.0


def test_a_coast_down_alone_gives_its_critical_speeds(tmp_path):
    """LP 5100 -> 2000 r/min at 100 r/min/s: both Table 1 criticals on 1xLP at every probe,
    each below the model's steady-state peak at that probe by the sweep delay (0-1 %)."""
    top = 5100.0
    run = sweep(top, 2000.0, 100.0)
    analysis = quietly(analyze_bag, write_run_bag(tmp_path / "coast", run, schedule=None),
                       plots=False)
    res, _ = direct_analysis(run)
    assert np.array_equal(analysis.result.amplitude, res.amplitude)
    lp = [c for c in analysis.critical_speeds if c.order == "1xLP"]
    assert {c.direction for c in analysis.critical_speeds} == {"coast-down"}
    for probe in ("D1_x", "D2_x"):
        model = steady_state_peaks("1xLP", run.probe_names.index(probe), 3000.0, top)
        got = sorted(c.rpm for c in lp if c.probe == probe)
        assert len(got) == len(model) == 2
        for g, m in zip(got, model):
            print(f"coast-down {probe}: {g:.1f} r/min, model peak {m:.1f} "
                  f"({100 * (g / m - 1):+.2f} %)")
            assert -0.01 < g / m - 1 < 0.0


def test_a_run_cut_at_half_reports_only_real_critical_speeds(run, full, tmp_path):
    """The 32 s run-up (LP 2000 -> 5100 r/min) cut at 50 % ends at ~3550 r/min LP, inside
    the half-power band of the 3528 r/min critical: that peak is not reported (the data
    end inside it); the two 1xHP criticals before it are, as in the whole run."""
    bag, _, complete = full
    analysis = quietly(analyze_bag, cut_bag(bag, tmp_path / "cut", 0.5), plots=False)
    end_rpm = analysis.result.speed_rpm[-1, analysis.result.order_index("1xLP")]
    assert 3528.0 < end_rpm < 3620.0
    assert {c.order for c in analysis.critical_speeds} == {"1xHP"}
    assert len(analysis.critical_speeds) == len([c for c in complete.critical_speeds
                                                 if c.order == "1xHP" and c.time_s < 12.0])
    for c in analysis.critical_speeds:
        same = [r.rpm for r in complete.critical_speeds if (r.order, r.probe) == (c.order,
                                                                                 c.probe)]
        assert min(abs(c.rpm / r - 1.0) for r in same) < 1e-3
    cut_lp = [c for c in analysis.rejected_peaks if c.order == "1xLP" and c.rpm > 3400.0]
    assert all("data edge" in c.reasons for c in cut_lp)


def test_a_killed_recording_of_the_default_run_up_has_no_spurious_critical_speeds(tmp_path):
    """The default run-up from rest (60 s), the recorder killed half-way (LP ~3100 r/min).
    Before the fix the start reported 1xLP/1xHP 'critical speeds' near 300 / 450 r/min
    with AFs of 100-3000: noise peaks and the drive settling onto the 300 r/min hold.
    Now those are rejected with their reasons and only the two 1xHP criticals the run
    crossed (HP 3510 and 4290 r/min on the model's Campbell diagram) are reported."""
    bag = cut_bag(simulated_bag(tmp_path / "run", 60.0, schedule="runup"), tmp_path / "cut",
                  0.5)
    analysis = quietly(analyze_bag, bag, plots=False)
    assert 25.0 < analysis.record.duration_s < 35.0
    got = analysis.critical_speeds
    assert got and {c.order for c in got} == {"1xHP"}
    assert all(3450 < c.rpm < 3650 or 4250 < c.rpm < 4400 for c in got)
    assert all(c.amplification_factor < 50 and c.flags == 0 for c in got)
    low = [c for c in analysis.rejected_peaks if c.rpm < 1000.0]
    assert low and all(c.reasons for c in low)
    absurd = [c for c in low if c.amplification_factor > 100]
    assert absurd and all({"absurd AF"} <= set(c.reasons) for c in absurd)
    data = analysis.to_dict()
    assert data["rejected_peaks"] and set(data["rejection_reasons"]) >= {"noise", "not swept"}


def test_a_given_bandwidth_is_used_or_refused_with_its_range(tmp_path, capsys):
    bag = simulated_bag(tmp_path / "short", 3.0, schedule="runup")
    # the value of the issue: 4.08 Hz on a run at 300 r/min now fits (the passband widens)
    assert quietly(analyze_bag, bag, plots=False, bandwidth_hz=4.08).result.bandwidth_hz \
        == 4.08
    with pytest.raises(RigError) as err:
        quietly(analyze_bag, bag, plots=False, bandwidth_hz=500.0)
    assert str(err.value).startswith("bandwidth_hz = 500.0: must be > 0 and < 100 Hz")
    assert rig_main(["analyze", str(bag), "--bandwidth", "500", "--no-plots",
                     "-o", str(tmp_path / "out")]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "bandwidth_hz = 500.0: must be > 0 and < 100 Hz" in lines[0]
