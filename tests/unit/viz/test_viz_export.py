"""`rig view` / `export_bag`: a bag of a simulated run -> .rrd, checked by reading it back.

The bags are written from the simulator core with the viewer's own CDR
encoder (rig_nodes.msgs, checked against rclpy in test_msgs_cdr.py) and the project's
BagWriter (rig_nodes/testing/sim_bag.py), so no ROS graph is needed.  Each .rrd
must pass ``rerun rrd verify`` and hold the expected entities with row counts
that follow from the block sizes and decimation strides; the offline 1x
tracks read back from the file must agree with the model's steady-state
unbalance response.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from rig_nodes import msgs as M
from rig_nodes.bag import BagWriter
from rig_nodes.cli import main as rig_main
from rig_nodes.errors import RigError
from rig_nodes.model.config import load_rotor_config
from rig_nodes.model.modal import RAD_S_PER_RPM
from rig_nodes.model.registry import build_model
from rig_nodes.model.unbalance import default_unbalances, unbalance_response
from rig_nodes.testing.sim_bag import START_NS, write_simulated_bag
from rig_nodes.viz import ViewOptions, default_output, export_bag
from rig_nodes.viz.rrd_read import entity_rows, scalar_column, verify_rrd

FS = 20_000.0
BLOCK = 1000
LP_RPM, RATIO = 3000.0, 1.5


@pytest.fixture(scope="module")
def model():
    cfg = load_rotor_config(None)
    return cfg, build_model("lumped", cfg)


def write_sim_bag(path: Path, model, seconds: float, *, topics=("probes", "bearing_forces",
                  "shaft_block", "shafts"), order_tracks: list[bytes] | None = None,
                  skip_blocks=()) -> Path:
    """A bag of the simulator at constant LP_RPM (HP = 1.5 LP), blocks of 1000 samples."""
    cfg, system = model
    params = {"block_size": BLOCK, "sample_rate_hz": FS, "lp_initial_rpm": LP_RPM,
              "hp_initial_rpm": RATIO * LP_RPM, "seed": 3}
    extra = [("/rig/order_tracks", M.ORDER_TRACK_ARRAY_TYPE, START_NS + i, raw)
             for i, raw in enumerate(order_tracks or [])]
    return write_simulated_bag(path, system, default_unbalances(cfg), seconds,
                               sim_params=params, topics=topics, skip_blocks=skip_blocks,
                               extra=extra).path


@pytest.fixture(scope="module")
def exported(tmp_path_factory, model):
    bag = write_sim_bag(tmp_path_factory.mktemp("view") / "run1", model, 3.0)
    summary = export_bag(bag, system=model[1])
    rows, static = entity_rows(summary.output)
    return summary, rows, static


def test_default_output_sits_in_the_bag_directory(exported, tmp_path):
    summary, _, _ = exported
    assert summary.output == summary.bag / "run1.rrd"
    assert default_output(tmp_path / "x.mcap") == tmp_path / "x.rrd"


def test_rrd_passes_rerun_verify(exported):
    result = verify_rrd(exported[0].output)
    assert result.ok, result.output


def test_row_counts_follow_from_blocks_and_strides(exported, model):
    summary, rows, _ = exported
    o = ViewOptions()
    n = 3.0 * FS                                      # 60000 samples per channel
    wave = n / (FS / o.waveform_rate_hz)              # every 4th sample: 15000
    for c in model[1].probe_channels:
        assert rows[f"probes/{c.name}"] == wave
    for c in model[1].bearing_channels:
        assert rows[f"forces/{c.name}"] == wave
    assert rows["shafts/lp_rpm"] == rows["shafts/hp_rpm"] == n / (FS / o.shaft_rate_hz)
    # A strip after every 1000th sample once 0.1 s of history exists: e = 1999 ... 59999.
    for station in ("D1", "D2", "D3", "D4"):
        assert rows[f"orbits/{station}"] == 59
    assert summary.sim_seconds == pytest.approx(3.0)
    assert summary.orders_source == "offline"


def test_offline_orders_cover_every_probe_and_order(exported, model):
    summary, rows, _ = exported
    n_orders = {k: v for k, v in rows.items() if k.startswith("orders/")}
    expected = {f"orders/{c.name}/{o}/{q}" for c in model[1].probe_channels
                for o in ("1xLP", "1xHP", "2xLP", "2xHP")
                for q in ("amplitude_pkpk", "phase_lag_deg", "quality", "polar")}
    assert set(n_orders) == expected
    # One estimate per 10 ms (output_rate 100 Hz) over ~3 s, the same for every series.
    counts = set(n_orders.values())
    assert len(counts) == 1 and 280 <= counts.pop() <= 300


def test_static_model_content_and_styles(exported):
    _, _, static = exported
    for path in ("model/campbell/branches", "model/campbell/excitation/1xLP",
                 "model/campbell/excitation/1xHP", "model/campbell/critical_speeds",
                 "model/modes/1/LP", "model/modes/1/HP", "model/modes/2/LP", "model/modes/3/HP",
                 "orbits/D1", "probes/D1_x", "orders/D1_x/1xLP/polar"):
        assert path in static, path


def test_blueprint_is_in_the_file(exported):
    from rerun.chunk import RrdReader
    reader = RrdReader(str(exported[0].output))
    assert [r.application_id for r in reader.recordings()] == ["rig"]
    assert len(reader.blueprints()) == 1


def test_offline_1x_tracks_in_the_file_match_the_steady_state_response(exported, model):
    """Independent methods: Kalman order tracking of the simulated probes (read back
    from the .rrd) vs the frequency-domain unbalance response of the same model."""
    cfg, system = model
    ref = unbalance_response(system, default_unbalances(cfg), [LP_RPM * RAD_S_PER_RPM])
    output = exported[0].output
    for channel, order in (("D1_x", "1xLP"), ("D2_y", "1xLP"), ("D3_x", "1xLP"),
                           ("D2_y", "1xHP"), ("D4_x", "1xHP")):
        bode = ref.bode(channel, order)
        t, amp = scalar_column(output, f"orders/{channel}/{order}/amplitude_pkpk")
        _, lag = scalar_column(output, f"orders/{channel}/{order}/phase_lag_deg")
        late = (t > 1.5) & (t < 2.5)      # transients gone, away from the smoother's end
        assert np.median(amp[late]) == pytest.approx(bode["amplitude_pkpk"][0], rel=0.02)
        d = (np.median(lag[late]) - bode["phase_lag_deg"][0] + 180.0) % 360.0 - 180.0
        assert abs(d) < 2.0
        # the speed timeline holds the LP speed
        speeds, _ = scalar_column(output, f"orders/{channel}/1xLP/amplitude_pkpk", "lp_rpm")
        assert np.all(np.abs(speeds - LP_RPM) <= 1)


def test_offline_tracks_from_keyphasor_angles_when_there_is_no_shaft_block(tmp_path, model):
    """Angles rebuilt from once-per-rev events (spline) instead of shaft_block."""
    cfg, system = model
    bag = write_sim_bag(tmp_path / "kp", model, 2.5, topics=("probes", "keyphasor"))
    summary = export_bag(bag, tmp_path / "kp.rrd")
    assert summary.orders_source == "offline"
    assert "shafts/lp_rpm" not in entity_rows(summary.output)[0]
    ref = unbalance_response(system, default_unbalances(cfg), [LP_RPM * RAD_S_PER_RPM])
    t, amp = scalar_column(summary.output, "orders/D2_y/1xLP/amplitude_pkpk")
    late = (t > 1.2) & (t < 2.0)
    assert np.median(amp[late]) == pytest.approx(ref.bode("D2_y", "1xLP")["amplitude_pkpk"][0],
                                                 rel=0.02)


def test_waveform_values_survive_the_round_trip(tmp_path, model):
    bag = write_sim_bag(tmp_path / "rt", model, 0.2, topics=("probes",))
    out = export_bag(bag, tmp_path / "rt.rrd", options=ViewOptions(waveform_rate_hz=0)).output
    from rig_nodes.bag import BagReader
    with BagReader(bag) as reader:
        blocks = [M.decode_sample_block(m.data) for m in reader.messages()]
    x = np.concatenate([b.data[:, 0] for b in blocks])
    t, v = scalar_column(out, "probes/D1_x")
    np.testing.assert_array_equal(v, x)
    np.testing.assert_allclose(t, np.arange(len(x)) / FS, atol=1e-9)


def test_recorded_order_tracks_are_used_as_recorded(tmp_path, model):
    arrays = [M.encode(M.order_track_array_values(
        0.5 + 0.01 * i, [{"channel": "D1_x", "order": "1xLP", "speed_rpm": 3000.0 + i,
                          "amplitude_pkpk": 10.0 + i, "unit": "um", "phase_lag_deg": 30.0,
                          "quality": 0},
                         {"channel": "D1_x", "order": "1xHP", "speed_rpm": 4500.0,
                          "amplitude_pkpk": 1.0, "unit": "um", "phase_lag_deg": 300.0,
                          "quality": 4}]), M.ORDER_TRACK_ARRAY) for i in range(7)]
    bag = write_sim_bag(tmp_path / "ot", model, 0.3, topics=("probes", "shaft_block"),
                        order_tracks=arrays)
    summary = export_bag(bag, tmp_path / "ot.rrd")
    assert summary.orders_source == "recorded"
    rows, _ = entity_rows(summary.output)
    assert {k for k in rows if k.startswith("orders/")} == {
        f"orders/D1_x/{o}/{q}" for o in ("1xLP", "1xHP")
        for q in ("amplitude_pkpk", "phase_lag_deg", "quality", "polar")}
    t, amp = scalar_column(summary.output, "orders/D1_x/1xLP/amplitude_pkpk")
    np.testing.assert_allclose(amp, 10.0 + np.arange(7))
    np.testing.assert_allclose(t, 0.5 + 0.01 * np.arange(7), atol=1e-9)
    speeds, _ = scalar_column(summary.output, "orders/D1_x/1xHP/phase_lag_deg", "hp_rpm")
    assert list(speeds) == [4500] * 7
    lp, _ = scalar_column(summary.output, "orders/D1_x/1xHP/phase_lag_deg", "lp_rpm")
    assert list(lp) == [3000 + i for i in range(7)]     # LP speed from the 1xLP track


def test_dropped_blocks_split_runs_without_inventing_samples(tmp_path, model):
    bag = write_sim_bag(tmp_path / "gap", model, 1.0, skip_blocks={7, 8})
    summary = export_bag(bag, tmp_path / "gap.rrd", system=None)
    rows, _ = entity_rows(summary.output)
    assert rows["probes/D1_x"] == (20 - 2) * BLOCK / 4
    # strips need 0.1 s of contiguous history: none at e = 7999/8999 (gap) nor 9999
    # (only one block after it), nor at 999
    assert rows["orbits/D1"] == 20 - 1 - 2 - 1


def test_truncated_bag_converts_up_to_the_damage(tmp_path, model):
    bag = write_sim_bag(tmp_path / "cut", model, 1.0)
    mcap = bag / "cut_0.mcap"
    data = mcap.read_bytes()
    mcap.write_bytes(data[:int(len(data) * 0.6)])
    (bag / "metadata.yaml").unlink()
    notes = []
    with warnings.catch_warnings():
        warnings.simplefilter("error")        # damage must come through `warn`, not raise
        summary = export_bag(bag, tmp_path / "cut.rrd", warn=notes.append)
    assert any("bag damaged" in n for n in notes)
    rows, _ = entity_rows(summary.output)
    kept = summary.messages["/rig/probes"]
    assert 0 < kept < 20
    assert rows["probes/D1_x"] == kept * BLOCK / 4
    assert verify_rrd(summary.output).ok


def test_malformed_messages_are_counted_and_skipped(tmp_path, model):
    bag = tmp_path / "bad"
    good = M.encode(M.sample_block_values(0.0, 1 / FS, 0, ["D1_x", "D1_y"], ["um", "um"],
                                          np.ones((BLOCK, 2))), M.SAMPLE_BLOCK)
    lying = M.sample_block_values(0.05, 1 / FS, 1, ["D1_x", "D1_y"], ["um", "um"],
                                  np.ones((BLOCK, 2)))
    lying["n_samples"] = 999                                 # does not match the data
    with BagWriter(bag) as w:
        tid = w.add_topic("/rig/probes", M.SAMPLE_BLOCK_TYPE)
        w.write(tid, good, 1)
        w.write(tid, M.encode(lying, M.SAMPLE_BLOCK), 2)
        w.write(tid, good[:100], 3)                          # cut short
    notes = []
    summary = export_bag(bag, tmp_path / "bad.rrd", warn=notes.append)
    assert summary.messages == {"/rig/probes": 1}
    assert summary.malformed == {"/rig/probes": 2}
    assert any("n_samples x channels" in n for n in notes)
    assert entity_rows(summary.output)[0]["probes/D1_x"] == BLOCK / 4


def test_bag_without_rig_topics_is_refused(tmp_path):
    bag = tmp_path / "other"
    with BagWriter(bag) as w:
        w.add_topic("/chatter", "std_msgs/msg/String")
    with pytest.raises(RigError, match="none of the rig's topics"):
        export_bag(bag, tmp_path / "o.rrd")


def test_cli_writes_verifies_and_reports(tmp_path, model, capsys):
    bag = write_sim_bag(tmp_path / "cli", model, 0.4)
    assert rig_main(["view", str(bag), "--verify", "--no-model"]) == 0
    out = capsys.readouterr().out
    assert (bag / "cli.rrd").is_file()
    assert "verified without error" in out and "order tracks: offline" in out


def test_cli_rejects_bad_options_naming_them(tmp_path, model, capsys):
    bag = write_sim_bag(tmp_path / "opt", model, 0.1, topics=("probes",))
    assert rig_main(["view", str(bag), "--waveform-rate", "nan", "--no-model"]) == 2
    assert "waveform_rate_hz = nan" in capsys.readouterr().err
    assert rig_main(["view", str(bag), "--orders", "1xXP", "--no-model"]) == 2
    assert "'1xXP'" in capsys.readouterr().err
