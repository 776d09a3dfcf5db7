"""Bad folders, a full disk and bad options give one clear RigError naming the path."""

from __future__ import annotations

import math
import os
import subprocess
import sys
import textwrap
import warnings

import pytest

from rig_nodes.bag import BagReader, BagWriter, WriterOptions
from rig_nodes.bag.metadata import BagMetadata
from rig_nodes.errors import ConfigError, RigError


def test_folder_under_a_file_is_a_clear_error(tmp_path):
    (tmp_path / "plain_file").write_text("x")
    target = tmp_path / "plain_file" / "bag"
    with pytest.raises(RigError, match=r"plain_file/bag.*cannot be created.*writable"):
        BagWriter(target)


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders anyway")
def test_read_only_folder_is_a_clear_error(tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o500)
    with pytest.raises(RigError, match=r"locked/bag.*cannot be created.*Permission denied"):
        BagWriter(locked / "bag")


def test_existing_bag_is_never_overwritten(tmp_path):
    BagWriter(tmp_path / "bag").close()
    before = (tmp_path / "bag" / "metadata.yaml").read_bytes()
    with pytest.raises(RigError, match=r"bag.*already exists"):
        BagWriter(tmp_path / "bag")
    assert (tmp_path / "bag" / "metadata.yaml").read_bytes() == before


DISK_FULL_CHILD = textwrap.dedent("""
    import resource, signal, sys
    from rig_nodes.bag import BagWriter, WriterOptions
    from rig_nodes.errors import RigError
    # A file-size limit makes writes beyond it fail like a full disk (EFBIG).
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    limit = int(sys.argv[2])
    bag = BagWriter(sys.argv[1], WriterOptions(chunk_size=8192))
    resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    topic = bag.add_topic("/chatter", "std_msgs/msg/String")
    written = 0
    try:
        for i in range(100000):
            payload = b"\\0\\1\\0\\0" + (f"block {i:06d} ".encode() * 40)
            bag.write(topic, payload, 10**9 + i)
            written += 1
    except RigError as exc:
        print("WRITE-ERROR", exc)
    try:
        bag.close()
    except RigError as exc:
        print("CLOSE-ERROR", exc)
    print("WRITTEN", written)
""")


def test_disk_full_is_a_rig_error_and_the_data_before_it_stays_readable(tmp_path):
    bag = tmp_path / "full"
    result = subprocess.run([sys.executable, "-c", DISK_FULL_CHILD, str(bag), "200000"],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr
    lines = dict(line.split(" ", 1) for line in result.stdout.splitlines())
    assert "full_0.mcap" in lines["WRITE-ERROR"] and "File too large" in lines["WRITE-ERROR"]
    assert "recording stopped" in lines["WRITE-ERROR"]
    assert "left without summary" in lines["CLOSE-ERROR"]
    written = int(lines["WRITTEN"])
    with warnings.catch_warnings(record=True):
        warnings.simplefilter("always")
        with BagReader(bag) as reader:
            got = [m.data for m in reader.messages()]
    expected = [b"\0\1\0\0" + f"block {i:06d} ".encode() * 40 for i in range(written)]
    # Everything that reached the file before the limit, in order; the limit cut the rest.
    assert got == expected[:len(got)] and 0.8 * written < len(got) <= written
    # metadata.yaml (written at open, refreshed while recording) never claims more than
    # the file holds.
    from rig_nodes.bag import read_metadata_file
    assert read_metadata_file(bag).message_count <= len(got)


def test_write_after_failure_and_after_close_refuse_clearly(tmp_path):
    bag = BagWriter(tmp_path / "bag")
    topic = bag.add_topic("/chatter", "std_msgs/msg/String")
    with pytest.raises(RigError, match="unknown"):
        bag.write(topic + 99, b"x", 1)
    bag.close()
    with pytest.raises(RigError, match="already closed"):
        bag.write(topic, b"x", 1)


@pytest.mark.parametrize("field, value, allowed", [
    ("compression", "gzip", "one of none, lz4, zstd"),
    ("chunk_interval", 0.0, "> 0"),
    ("chunk_interval", math.nan, "finite"),
    ("chunk_size", 10, ">= 1024"),
    ("fsync_interval", -1.0, ">= 0"),
])
def test_bad_writer_options_name_field_value_and_range(field, value, allowed):
    with pytest.raises(ConfigError) as error:
        WriterOptions(**{field: value})
    text = str(error.value)
    assert text.startswith(f"{field} = ") and repr(value) in text and allowed in text


def test_unknown_message_type_is_a_clear_error(tmp_path):
    with BagWriter(tmp_path / "bag") as bag:
        with pytest.raises(RigError, match=r"no_such_pkg/msg/Thing.*AMENT_PREFIX_PATH"):
            bag.add_topic("/x", "no_such_pkg/msg/Thing")
        with pytest.raises(RigError, match=r"'not a type'.*package/msg/Type"):
            bag.add_topic("/y", "not a type")


@pytest.mark.parametrize("change, field", [
    ({"version": 10}, "version"),
    ({"storage_identifier": "sqlite3"}, "storage_identifier"),
    ({"message_count": -1}, "message_count"),
    ({"duration": {"nanoseconds": "soon"}}, "duration.nanoseconds"),
])
def test_bad_metadata_fields_are_named(change, field):
    good = BagMetadata(relative_file_paths=("a_0.mcap",), topics=()).to_dict()
    with pytest.raises(RigError, match=rf"rosbag2_bagfile_information\.{field} = "):
        BagMetadata.from_dict({**good, **change})


def test_metadata_that_is_a_link_to_another_file_is_never_quoted(tmp_path):
    """metadata.yaml pointing at a file that is not a bag's metadata (a symlink into /etc,
    here a stand-in) is refused by what it is, without its content."""
    from rig_nodes.bag.metadata import read_metadata_file
    secret = tmp_path / "passwd"
    secret.write_text("root:x:0:0:root:/root:/bin/bash\n")
    bag = tmp_path / "bag"
    bag.mkdir()
    (bag / "metadata.yaml").symlink_to(secret)
    with pytest.raises(RigError) as caught:
        read_metadata_file(bag)
    assert "not a bag's metadata" in str(caught.value)
    assert "root:x" not in str(caught.value)
