"""`rig info` and `rig export` on a small bag of known content (written here with rclpy).

The bag: 20 probe blocks of a known sine (one missing: a gap), order tracks with
known rows, the simulator's ready line on /rosout, two /rig/faults messages.
`rig info --json` must report what was written; `rig export` in each format must
give back the samples and rows, read by pandas / h5py (not by the exporter).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

pytest.importorskip("rig_interfaces")

from rig_nodes.bag import BagWriter, QosProfile
from rig_nodes.cli import main

DT = 1e-3               # sample period, s
N = 50                  # samples per block
BLOCKS = 20
MISSING = 7             # this block is not in the bag: a 0.1 s gap
CHANNELS = ["D1_x", "D1_y"]
WALL0_NS = 1_700_000_000_000_000_000
RELIABLE = QosProfile(history="unknown", depth=0)


def probe_value(t, c):
    return (c + 1) * np.sin(2 * math.pi * 5.0 * t)


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    from rcl_interfaces.msg import Log
    from rclpy.serialization import serialize_message
    from rig_interfaces.msg import OrderTrack, OrderTrackArray, SampleBlock
    from std_msgs.msg import String
    path = tmp_path_factory.mktemp("info") / "run"
    with BagWriter(path) as w:
        ids = {name: w.add_topic(name, kind, (RELIABLE,)) for name, kind in [
            ("/rig/probes", "rig_interfaces/msg/SampleBlock"),
            ("/rig/order_tracks", "rig_interfaces/msg/OrderTrackArray"),
            ("/rosout", "rcl_interfaces/msg/Log"), ("/rig/faults", "std_msgs/msg/String")]}
        log = Log(name="rig.simulator", msg="ready: fe model, rotor config /x/rotor.yaml, "
                  "20000 Hz, blocks of 50, batch (as fast as subscribers take), speeds from "
                  "schedule 'runup'")
        w.write(ids["/rosout"], serialize_message(log), 0, WALL0_NS)
        for b in range(BLOCKS):
            t0 = b * N * DT
            stamp = round(t0 * 1e9)
            if b != MISSING:
                t = t0 + np.arange(N) * DT
                data = np.column_stack([probe_value(t, c) for c in range(2)]).ravel()
                msg = SampleBlock(sequence=b, sample_period=DT, channel_names=CHANNELS,
                                  units=["um", "um"], n_samples=N, data=data.tolist())
                msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp, 10**9)
                # wall clock: 0.5 s of publishing for 1 s of sim time
                w.write(ids["/rig/probes"], serialize_message(msg), stamp,
                        WALL0_NS + stamp // 2)
            arr = OrderTrackArray(tracks=[
                OrderTrack(channel=ch, order="1xLP", speed_rpm=300.0 + b, unit="um",
                           amplitude_pkpk=2.0 * (c + 1), phase_lag_deg=10.0 * b, quality=b % 2)
                for c, ch in enumerate(CHANNELS)])
            arr.header.stamp.sec, arr.header.stamp.nanosec = divmod(stamp, 10**9)
            w.write(ids["/rig/order_tracks"], serialize_message(arr), stamp + 1,
                    WALL0_NS + stamp // 2)
            if b in (3, 12):
                w.write(ids["/rig/faults"], serialize_message(String(data=f"fault {b}")),
                        stamp + 2, WALL0_NS + stamp // 2)
    return path


def run_json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_rig_info_reports_the_run_the_faults_and_the_gap(bag, capsys):
    d = run_json(capsys, ["info", str(bag), "--json"])
    counts = {t["name"]: t["message_count"] for t in d["topics"]}
    assert counts == {"/rig/probes": BLOCKS - 1, "/rig/order_tracks": BLOCKS, "/rosout": 1,
                      "/rig/faults": 2}
    types = {t["name"]: t["type"] for t in d["topics"]}
    assert types["/rig/probes"] == "rig_interfaces/msg/SampleBlock"
    last = (BLOCKS - 1) * N * DT
    assert d["sim_duration_s"] == pytest.approx(last + 2e-9, abs=1e-6)
    assert d["wall_duration_s"] == pytest.approx(last / 2, abs=1e-6)
    assert d["run"]["model"] == "fe" and d["run"]["schedule"] == "runup"
    assert d["run"]["rotor_config"] == "/x/rotor.yaml"
    assert d["faults"]["message_count"] == 2
    assert d["faults"]["first_s"] == pytest.approx(3 * N * DT, abs=1e-6)
    gap = [(MISSING - 1) * N * DT, (MISSING + 1) * N * DT]
    assert d["gaps_s"] == [pytest.approx(gap)]
    assert main(["info", str(bag)]) == 0
    text = capsys.readouterr().out
    assert "wall time" in text and "schedule runup" in text and "2 messages on /rig/faults" in text


def test_rig_info_refuses_what_is_not_a_bag(tmp_path, capsys):
    (tmp_path / "x.mcap").write_bytes(b"not an mcap file at all")
    assert main(["info", str(tmp_path / "x.mcap")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("rig info: error:") and "Traceback" not in err


def expected_probes():
    t = np.concatenate([b * N * DT + np.arange(N) * DT for b in range(BLOCKS) if b != MISSING])
    return t, probe_value(t, 0), probe_value(t, 1)


@pytest.mark.parametrize("fmt", ["csv", "parquet", "hdf5"])
def test_export_gives_back_the_samples_and_the_order_rows(bag, tmp_path, capsys, fmt):
    import pandas as pd
    out = tmp_path / ("t.h5" if fmt == "hdf5" else "tables")
    assert main(["export", str(bag), "--format", fmt, "--output", str(out)]) == 0
    capsys.readouterr()
    if fmt == "hdf5":
        import h5py
        with h5py.File(out) as f:
            assert set(f) == {"probes", "order_tracks"}
            probes, tracks = (pd.DataFrame({k: f[g][k][()] for k in f[g].attrs["columns"]})
                              for g in ("probes", "order_tracks"))
            tracks["order"] = tracks["order"].str.decode("utf-8")
    else:
        read = pd.read_csv if fmt == "csv" else pd.read_parquet
        probes, tracks = read(out / f"probes.{fmt}"), read(out / f"order_tracks.{fmt}")
    t, x, y = expected_probes()
    assert list(probes.columns) == ["time_s", "D1_x_um", "D1_y_um"]
    np.testing.assert_allclose(probes["time_s"], t, atol=1e-9)
    np.testing.assert_allclose(probes["D1_x_um"], x, atol=1e-12)
    np.testing.assert_allclose(probes["D1_y_um"], y, atol=1e-12)
    assert len(tracks) == 2 * BLOCKS
    assert set(tracks["order"]) == {"1xLP"}
    assert list(tracks["amplitude_pkpk_um"][:2]) == [2.0, 4.0]
    assert list(tracks["speed_rpm"][::2]) == [300.0 + b for b in range(BLOCKS)]
    assert list(tracks["quality"][::2]) == [b % 2 for b in range(BLOCKS)]


def test_export_refuses_a_topic_it_cannot_tabulate(bag, tmp_path, capsys):
    assert main(["export", str(bag), "--format", "csv", "--topics", "/rosout",
                 "--output", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "--topics: '/rosout'" in err and "not a table" in err
    assert main(["export", str(bag), "--format", "csv", "--topics", "/nope"]) == 2
    assert "'/nope' is not in bag" in capsys.readouterr().err


def test_the_logged_run_names_the_schedule_for_rig_analyze(bag, tmp_path):
    """A batch run publishes no /rig/schedule_state: rig analyze takes the operating range
    from the schedule the simulator's ready line names."""
    from rig_nodes.bag.rig_info import logged_run
    assert logged_run(bag) == {"model": "fe", "rotor_config": "/x/rotor.yaml",
                               "schedule": "runup", "speed_source": None}
    lone = tmp_path / "none"
    with BagWriter(lone) as w:
        w.add_topic("/rig/probes", "rig_interfaces/msg/SampleBlock", (RELIABLE,))
    assert logged_run(lone) == {}
