"""A bag whose writer is killed at any moment opens in rosbags and in BagReader.

A SIGKILL leaves on disk exactly what the writer had handed to the OS, so a
copy of the bag directory taken between two calls of the writer -- or between
two system calls inside one of its flushes -- is what a kill at that moment
leaves behind. A fake clock makes the chunk and metadata timing deterministic.
"""

from __future__ import annotations

import shutil
import warnings
from pathlib import Path

import pytest

from rig_nodes.bag import (
    BagReader,
    BagWriter,
    WriterOptions,
    crash_safe_file,
    read_metadata_file,
)

from bag_fixtures import T0_NS, TOPICS, make_messages

RATE_HZ = 100                       # messages per topic and second of fake time
OPTIONS = WriterOptions(chunk_interval=0.5, metadata_interval=0.5)


def rosbags_read(path: Path) -> list[tuple[str, int, bytes]]:
    """(topic, log time, bytes) of every message, as rosbags reads the bag or file."""
    from rosbags.rosbag2 import Reader
    with Reader(path) as reader:
        return [(c.topic, t, bytes(d)) for c, t, d in reader.messages()]


def project_read(path: Path):
    with warnings.catch_warnings(record=True):
        warnings.simplefilter("always")
        with BagReader(path) as reader:
            return [m.data for m in reader.messages()], list(reader.damage)


def record(bag: Path, messages, on_step=None):
    """Write ``messages`` at RATE_HZ of fake time; ``on_step(i, now)`` after each write."""
    now = [0.0]
    writer = BagWriter(bag, OPTIONS, clock=lambda: now[0])
    ids = {topic: writer.add_topic(topic, type_name, qos)
           for topic, type_name, _, qos in TOPICS}
    for i, m in enumerate(messages):
        now[0] = (i // len(TOPICS)) / RATE_HZ
        writer.write(ids[m.topic], m.data, m.log_time_ns)
        if on_step:
            on_step(i, now[0])
    return writer, now


def test_killed_at_any_moment_opens_in_rosbags_with_metadata_within_a_second(tmp_path):
    messages = make_messages(300, period_ns=10_000_000)     # 3 s, log time = fake time
    snapshots = []

    def snapshot(i, now):
        if i % 29 == 0:
            dest = tmp_path / f"killed_{i:04d}" / "bag"
            shutil.copytree(tmp_path / "bag", dest)
            snapshots.append((dest, i, now))

    writer, _ = record(tmp_path / "bag", messages, snapshot)
    writer.close()
    assert len(snapshots) > 25
    for dest, i, _now in snapshots:
        written = messages[:i + 1]
        got = rosbags_read(dest)   # metadata.yaml present, MCAP ends with a valid footer
        assert [d for _, _, d in got] == [m.data for m in written[:len(got)]]
        ours, damage = project_read(dest)
        assert ours == [d for _, _, d in got]
        assert [d.kind for d in damage] == ["unclosed"]
        # Data lost: what was written after the last chunk reached the file.
        lost_s = (written[-1].log_time_ns - (got[-1][1] if got else T0_NS)) / 1e9
        assert lost_s <= OPTIONS.chunk_interval + 1 / RATE_HZ, (i, lost_s)
        # metadata.yaml trails the file by at most about the metadata interval.
        meta = read_metadata_file(dest)
        assert meta.message_count <= len(got)
        behind = got[meta.message_count:]
        if behind:
            behind_s = (behind[-1][1] - behind[0][1]) / 1e9
            assert behind_s <= OPTIONS.chunk_interval + OPTIONS.metadata_interval, (i, behind_s)
        if meta.message_count:
            file_duration_s = (got[-1][1] - got[0][1]) / 1e9
            assert 0 <= file_duration_s - meta.duration_ns / 1e9 <= 1.0
            assert meta.starting_time_ns == got[0][1] == T0_NS
            counts = {t.name: t.message_count for t in meta.topics}
            for topic, n in counts.items():
                assert n <= sum(1 for t, _, _ in got if t == topic)


def test_every_system_call_of_a_flush_leaves_a_readable_file(tmp_path, monkeypatch):
    """Kill between any two writes of the tail rewrite: still a valid MCAP file."""
    states: list[bytes] = []
    real_write = crash_safe_file.CrashSafeFile._write

    def write_and_snapshot(self, data, offset):
        real_write(self, data, offset)
        states.append(Path(self.path).read_bytes())

    monkeypatch.setattr(crash_safe_file.CrashSafeFile, "_write", write_and_snapshot)
    messages = make_messages(120, period_ns=10_000_000)
    writer, _ = record(tmp_path / "bag", messages)
    writer.close()
    monkeypatch.undo()
    assert len(states) >= 15   # 1 + 4 per chunk and for the closing metadata record + 2
    final = states[-1]
    previous = 0
    for k, state in enumerate(states):
        path = tmp_path / "states" / f"{k:03d}.mcap"
        path.parent.mkdir(exist_ok=True)
        path.write_bytes(state)
        got = rosbags_read(path)
        ours, _ = project_read(path)
        assert ours == [d for _, _, d in got], k
        assert [d for _, _, d in got] == [m.data for m in messages[:len(got)]], k
        assert len(got) >= previous, k       # a rewrite never loses what was there
        previous = len(got)
    assert len(rosbags_read(tmp_path / "states" / f"{len(states) - 1:03d}.mcap")) == \
        len(messages)
    assert final == (tmp_path / "bag" / "bag_0.mcap").read_bytes()


def test_closed_bag_has_no_trace_of_the_provisional_tails(tmp_path):
    from mcap.reader import make_reader
    messages = make_messages(200, period_ns=10_000_000)
    writer, _ = record(tmp_path / "bag", messages)
    writer.close()
    data = (tmp_path / "bag" / "bag_0.mcap").read_bytes()
    assert data.count(crash_safe_file.MAGIC) == 2          # the opening and the closing one
    with open(tmp_path / "bag" / "bag_0.mcap", "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary.statistics.message_count == len(messages)
        assert len(summary.chunk_indexes) >= 3
        assert [m.data for _, _, m in reader.iter_messages(log_time_order=False)] == \
            [m.data for m in messages]
    with BagReader(tmp_path / "bag") as reader:
        assert reader.complete and reader.message_count == len(messages)


def test_metadata_yaml_exists_from_the_start(tmp_path):
    writer = BagWriter(tmp_path / "bag")
    meta = read_metadata_file(tmp_path / "bag")
    assert meta is not None and meta.message_count == 0 and meta.relative_file_paths == \
        ("bag_0.mcap",)
    assert rosbags_read(tmp_path / "bag") == []
    writer.close()


@pytest.mark.parametrize("stale_by", [1, 7])
def test_stale_metadata_next_to_an_intact_file_is_reported_and_overruled(tmp_path, stale_by):
    messages = make_messages(20)
    writer, _ = record(tmp_path / "bag", messages)
    writer.close()
    meta_path = tmp_path / "bag" / "metadata.yaml"
    text = meta_path.read_text()
    total = len(messages)
    meta_path.write_text(text.replace(f"message_count: {total}\n",
                                      f"message_count: {total - stale_by}\n", 1))
    with warnings.catch_warnings(record=True):
        warnings.simplefilter("always")
        with BagReader(tmp_path / "bag") as reader:
            assert reader.metadata.message_count == total
            assert [d.kind for d in reader.damage] == ["stale"]
            assert f"says {total - stale_by} messages" in str(reader.damage[0])
