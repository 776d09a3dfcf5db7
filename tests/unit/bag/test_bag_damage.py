"""BagReader on damaged bags: truncated, corrupt, unclosed, without metadata.yaml.

Which messages are "before the damage" is decided independently of the
reader: in an uncompressed bag each payload appears verbatim in the file, so
a message survives a cut at byte B exactly when ``file.find(payload) +
len(payload) <= B`` (payloads are unique). Chunk boundaries come from the
mcap library's reading of the intact file.
"""

from __future__ import annotations

import shutil
import warnings
from pathlib import Path

import pytest

from rig_nodes.bag import BagDamageWarning, BagReader, BagWriter, WriterOptions
from rig_nodes.errors import RigError

from bag_fixtures import T0_NS, TOPICS, make_messages, write_bag

N = 40


@pytest.fixture(scope="module")
def messages():
    return make_messages(N)


@pytest.fixture(scope="module")
def intact(tmp_path_factory, messages):
    """An uncompressed bag with a chunk boundary every 25 messages."""
    return write_bag(tmp_path_factory.mktemp("intact") / "run", messages, flush_every=25)


def chunk_indexes(mcap_path: Path):
    from mcap.reader import make_reader
    with open(mcap_path, "rb") as f:
        return make_reader(f).get_summary().chunk_indexes


def copy_cut(bag: Path, dest: Path, size: int | None = None, keep_metadata=False) -> Path:
    """A copy of the bag (same file name), its MCAP cut to ``size`` bytes, by default
    without metadata.yaml (as a killed recorder leaves it)."""
    dest.mkdir()
    data = (bag / f"{bag.name}_0.mcap").read_bytes()
    (dest / f"{bag.name}_0.mcap").write_bytes(data if size is None else data[:size])
    if keep_metadata:
        shutil.copy(bag / "metadata.yaml", dest / "metadata.yaml")
    return dest


def read_all(path: Path):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with BagReader(path) as reader:
            got = list(reader.messages())
            damage = list(reader.damage)
    assert [str(w.message) for w in caught if w.category is BagDamageWarning] == \
        [str(d) for d in damage]
    return got, damage


def cut_offsets(intact: Path) -> list[int]:
    """Mid-chunk, exactly at and around chunk ends, inside the summary and footer."""
    data = (intact / "run_0.mcap").read_bytes()
    offsets = {9, 40, len(data) - 3, len(data) - 30, len(data) - 60}
    for index in chunk_indexes(intact / "run_0.mcap"):
        start, end = index.chunk_start_offset, index.chunk_start_offset + index.chunk_length
        offsets |= {start + 20, start + 200, (start + end) // 2, end - 1, end, end + 1,
                    end + index.message_index_length + 1}
    summary_start = data.rfind(b"\x0f")  # not exact; only needs to land somewhere late
    offsets |= {summary_start + 5}
    return sorted(o for o in offsets if 0 < o < len(data))


def test_truncated_anywhere_gives_exactly_the_messages_before_the_cut(intact, messages,
                                                                      tmp_path):
    data = (intact / "run_0.mcap").read_bytes()
    ends = [data.find(m.data) + len(m.data) for m in messages]
    assert len(set(ends)) == len(ends) and min(ends) > 0   # payloads unique and present
    for cut in cut_offsets(intact):
        bag = copy_cut(intact, tmp_path / f"cut{cut}", cut)
        got, damage = read_all(bag)
        expected = [m for m, end in zip(messages, ends) if end <= cut]
        assert [(g.topic, g.data, g.log_time_ns) for g in got] == \
            [(m.topic, m.data, m.log_time_ns) for m in expected], f"cut at byte {cut}"
        assert damage, f"cut at byte {cut} not reported"
        assert all(str(bag) in str(d) and "byte" in str(d) for d in damage)


def test_cut_inside_chunk_reports_where_and_how_much_was_recovered(intact, messages, tmp_path):
    first = chunk_indexes(intact / "run_0.mcap")[1]   # the second chunk
    cut = first.chunk_start_offset + first.chunk_length // 2
    got, damage = read_all(copy_cut(intact, tmp_path / "mid", cut))
    recovered = len(got) - 25
    assert 0 < recovered < 25
    assert len(damage) == 1 and damage[0].offset == first.chunk_start_offset
    assert f"{recovered} of its messages were recovered" in str(damage[0])


@pytest.mark.parametrize("compression", ["lz4", "zstd"])
def test_truncated_compressed_chunk_keeps_every_complete_chunk(compression, messages, tmp_path):
    bag = write_bag(tmp_path / "c", messages, WriterOptions(compression=compression),
                    flush_every=25)
    indexes = chunk_indexes(bag / "c_0.mcap")
    last = indexes[-1]
    cut = last.chunk_start_offset + last.chunk_length // 2
    got, damage = read_all(copy_cut(bag, tmp_path / "cut", cut))
    complete = 25 * (len(indexes) - 1)
    # A prefix of what was written, at least every message of the complete chunks.
    assert [g.data for g in got] == [m.data for m in messages[:len(got)]]
    assert complete <= len(got) < len(messages)
    assert damage and damage[0].offset == last.chunk_start_offset


def test_corrupt_chunk_with_summary_is_skipped_and_named(intact, messages, tmp_path):
    indexes = chunk_indexes(intact / "run_0.mcap")
    bad = indexes[1]
    bag = copy_cut(intact, tmp_path / "flip", keep_metadata=True)
    path = bag / "run_0.mcap"
    data = bytearray(path.read_bytes())
    data[bad.chunk_start_offset + bad.chunk_length - 100] ^= 0xFF   # inside a payload
    path.write_bytes(bytes(data))
    got, damage = read_all(bag)
    lost = [m for m in messages
            if bad.chunk_start_offset < data.find(m.data) < bad.chunk_start_offset
            + bad.chunk_length or m.data not in data]
    assert len(lost) == 25
    assert [g.data for g in got] == [m.data for m in messages if m not in lost]
    assert len(damage) == 1 and damage[0].offset == bad.chunk_start_offset
    assert "CRC mismatch" in str(damage[0]) and damage[0].lost_messages == 25


@pytest.mark.parametrize("bad_chunk", [0, 1])
def test_corrupt_chunk_without_summary_is_skipped_and_the_walk_continues(intact, messages,
                                                                         tmp_path, bad_chunk):
    """Chunk 0 also holds the only channel records: they are salvaged from it."""
    indexes = chunk_indexes(intact / "run_0.mcap")
    bad = indexes[bad_chunk]
    summary_cut = indexes[-1].chunk_start_offset + indexes[-1].chunk_length \
        + indexes[-1].message_index_length
    bag = copy_cut(intact, tmp_path / "flip", summary_cut)
    path = bag / "run_0.mcap"
    data = bytearray(path.read_bytes())
    data[bad.chunk_start_offset + bad.chunk_length - 100] ^= 0xFF
    path.write_bytes(bytes(data))
    got, damage = read_all(bag)
    lost = range(25 * bad_chunk, 25 * bad_chunk + 25)
    assert [g.data for g in got] == [m.data for i, m in enumerate(messages) if i not in lost]
    corrupt = [d for d in damage if d.offset == bad.chunk_start_offset]
    # The message index after the chunk still says how many were lost.
    assert len(corrupt) == 1 and corrupt[0].lost_messages == 25


def test_bag_without_metadata_yaml_rebuilds_the_same_metadata(intact, tmp_path):
    bag = copy_cut(intact, tmp_path / "nometa")
    from rig_nodes.bag import read_metadata_file
    original = read_metadata_file(intact)
    with BagReader(bag) as reader:
        assert reader.complete and reader.metadata_file is None
        rebuilt = reader.metadata
    assert rebuilt == original


def test_unclosed_bag_loses_at_most_one_chunk_interval(tmp_path):
    """A snapshot of the file while the writer is open = what a SIGKILL leaves behind.

    A fake clock makes the chunk timing deterministic: 100 messages/s and a
    0.5 s chunk interval, snapshot after 2.37 s.
    """
    now = [0.0]
    messages = make_messages(300)
    writer = BagWriter(tmp_path / "live", WriterOptions(chunk_interval=0.5),
                       clock=lambda: now[0])
    ids = {topic: writer.add_topic(topic, type_name) for topic, type_name, _, _ in TOPICS}
    per_tick = len(TOPICS)
    for i, m in enumerate(messages):
        now[0] = (i // per_tick) * 0.01
        if now[0] > 2.37:
            break
        writer.write(ids[m.topic], m.data, m.log_time_ns)
    snapshot = copy_cut(tmp_path / "live", tmp_path / "killed")
    writer.close()
    got, damage = read_all(snapshot)
    written = [m for m in messages if (m.log_time_ns - T0_NS) / 1e9 <= 2.37]
    assert [g.data for g in got] == [m.data for m in written[:len(got)]]
    lost_s = (written[-1].log_time_ns - got[-1].log_time_ns) / 1e9
    assert 0 < lost_s <= 0.5 + 0.01
    assert any("did not close" in str(d) or "not closed" in str(d) for d in damage)


def test_malformed_metadata_yaml_is_reported_and_the_mcap_still_read(intact, messages,
                                                                     tmp_path):
    bag = copy_cut(intact, tmp_path / "badmeta")
    (bag / "metadata.yaml").write_text("rosbag2_bagfile_information:\n  version: [\n")
    got, damage = read_all(bag)
    assert len(got) == len(messages)
    assert len(damage) == 1 and "metadata.yaml" in str(damage[0]) and "line" in str(damage[0])


def test_not_a_bag_errors_name_the_path(tmp_path):
    with pytest.raises(RigError, match="no such directory or file"):
        BagReader(tmp_path / "missing")
    (tmp_path / "empty").mkdir()
    with pytest.raises(RigError, match=r"empty.*no \.mcap file"):
        BagReader(tmp_path / "empty")
    (tmp_path / "text.mcap").write_text("hello, not an mcap file")
    with pytest.raises(RigError, match=r"text\.mcap.*not an MCAP file"):
        BagReader(tmp_path / "text.mcap")


def test_renamed_mcap_file_is_found_and_reported(intact, messages, tmp_path):
    bag = tmp_path / "moved"
    shutil.copytree(intact, bag)
    (bag / "run_0.mcap").rename(bag / "renamed_0.mcap")
    got, damage = read_all(bag)
    assert len(got) == len(messages)
    assert len(damage) == 1 and "run_0.mcap" in str(damage[0]) and "renamed_0.mcap" in \
        str(damage[0])
    (bag / "renamed_0.mcap").unlink()
    with pytest.raises(RigError, match=r"moved.*no \.mcap file"):
        BagReader(bag)
