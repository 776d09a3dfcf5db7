"""``rig bag info`` and ``rig bag reindex`` on closed, killed, cut and stale bags, and bad input.

A "killed" bag is a copy of the bag directory taken while the writer is
open: exactly what a SIGKILL leaves on disk (see test_bag_killed.py).
"""

from __future__ import annotations

import json
import shutil
import subprocess
import warnings
from pathlib import Path

import pytest

from rig_nodes.bag import BagReader, BagWriter, WriterOptions, read_metadata_file
from rig_nodes.cli import main
from rig_nodes.ros_env import venv_python

from bag_fixtures import T0_NS, TOPICS, make_messages

N = 200                                  # messages per topic, 10 ms apart


@pytest.fixture(scope="module")
def bags(tmp_path_factory):
    """``closed``: a whole bag; ``killed``: a copy of it taken at 1.3 s while being written."""
    root = tmp_path_factory.mktemp("bags")
    now = [0.0]
    writer = BagWriter(root / "closed", WriterOptions(chunk_interval=0.25),
                       clock=lambda: now[0])
    ids = {t: writer.add_topic(t, ty, q) for t, ty, _, q in TOPICS}
    messages = make_messages(N)
    for i, m in enumerate(messages):
        now[0] = (i // len(TOPICS)) * 0.01
        writer.write(ids[m.topic], m.data, m.log_time_ns)
        if i == 130 * len(TOPICS):
            shutil.copytree(root / "closed", root / "killed")
    writer.close()
    return root, messages


def copy(bag: Path, dest: Path) -> Path:
    shutil.copytree(bag, dest)
    return dest


def read(path: Path):
    with warnings.catch_warnings(record=True):
        warnings.simplefilter("always")
        with BagReader(path) as reader:
            return [(m.topic, m.data, m.log_time_ns, m.publish_time_ns, m.sequence)
                    for m in reader.messages()], reader.complete


def rosbags_messages(path: Path):
    from rosbags.rosbag2 import Reader
    with Reader(path) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        return [(c.topic, bytes(d), t) for c, t, d in reader.messages()], counts, \
            reader.duration


def rig(*args: str):
    """The console script as a user runs it: (exit code, stdout, stderr)."""
    result = subprocess.run([str(Path(venv_python()).parent / "rig"), *args],
                            capture_output=True, text=True, timeout=120)
    return result.returncode, result.stdout, result.stderr


def test_info_gives_topics_counts_rates_and_duration(bags, capsys):
    root, messages = bags
    assert main(["bag", "info", str(root / "closed"), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["state"] == "closed" and info["message_count"] == len(messages)
    assert info["duration_s"] == (messages[-1].log_time_ns - messages[0].log_time_ns) / 1e9
    assert info["time_base"] == "wall" and info["start_s"] == T0_NS / 1e9
    assert {t["name"]: t["message_count"] for t in info["topics"]} == \
        {topic: N for topic, *_ in TOPICS}
    assert all(t["rate_hz"] == pytest.approx(100.0, rel=1e-3) for t in info["topics"])
    assert main(["bag", "info", str(root / "closed")]) == 0
    text = capsys.readouterr().out
    assert "duration:   1.990 s" in text and "/rig/shafts" in text and "100.0 Hz" in text


def test_info_on_a_killed_bag_says_not_closed_and_exits_0(bags, capsys):
    root, _ = bags
    assert main(["bag", "info", str(root / "killed"), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["state"].startswith("not closed")
    assert info["message_count"] >= 120 * len(TOPICS)


def test_reindex_rewrites_a_killed_bag_with_a_summary_and_keeps_the_original(bags, tmp_path,
                                                                             capsys):
    root, messages = bags
    bag = copy(root / "killed", tmp_path / "killed")
    before, complete = read(bag)
    original = (bag / "closed_0.mcap").read_bytes()
    assert not complete
    assert main(["bag", "reindex", str(bag)]) == 0
    out = capsys.readouterr().out
    assert "not closed" in out and "rewritten with a summary" in out and ".orig" in out
    assert (bag / "closed_0.mcap.orig").read_bytes() == original
    after, complete = read(bag)
    assert complete and after == before      # same messages, times, sequence numbers
    got, counts, _ = rosbags_messages(bag)
    assert [(t, d) for t, d, _ in got] == [(t, d) for t, d, *_ in before]
    meta = read_metadata_file(bag)
    assert meta.message_count == len(before) == sum(counts.values())
    assert meta.duration_ns == before[-1][2] - before[0][2]
    # Again: nothing left to repair, no second backup.
    assert main(["bag", "reindex", str(bag)]) == 0
    assert "up to date" in capsys.readouterr().out
    assert sorted(p.name for p in bag.iterdir()) == ["closed_0.mcap", "closed_0.mcap.orig",
                                                     "metadata.yaml"]


@pytest.mark.parametrize("fraction", [0.31, 0.5, 0.77, 0.999])
def test_reindex_makes_a_bag_cut_anywhere_readable_by_rosbags(bags, tmp_path, fraction):
    root, _ = bags
    data = (root / "closed" / "closed_0.mcap").read_bytes()
    bag = tmp_path / "cut"
    bag.mkdir()
    (bag / "closed_0.mcap").write_bytes(data[:int(len(data) * fraction)])
    readable, _ = read(bag)
    assert 0 < len(readable) <= N * len(TOPICS)   # 0.999: only the summary is cut
    code, out, err = rig("bag", "info", str(bag))
    assert code == 2 and "is damaged" in err and "Traceback" not in err
    code, out, err = rig("bag", "reindex", str(bag), "--delete-original")
    assert code == 0, err
    assert "original deleted" in out and not (bag / "closed_0.mcap.orig").exists()
    got, counts, duration = rosbags_messages(bag)
    assert [(t, d, lt) for t, d, lt in got] == [(t, d, lt) for t, d, lt, *_ in readable]
    assert duration == readable[-1][2] - readable[0][2] + 1       # rosbags adds 1 ns
    assert rig("bag", "info", str(bag))[0] == 0


def test_reindex_writes_missing_or_stale_metadata_and_leaves_an_intact_file_alone(bags,
                                                                                 tmp_path,
                                                                                 capsys):
    root, messages = bags
    bag = copy(root / "closed", tmp_path / "stale")
    original = (bag / "closed_0.mcap").read_bytes()
    good = (bag / "metadata.yaml").read_text()
    (bag / "metadata.yaml").write_text(good.replace(f"message_count: {len(messages)}\n",
                                                    "message_count: 17\n", 1))
    assert main(["bag", "reindex", str(bag)]) == 0
    assert "said 17 messages" in capsys.readouterr().out
    assert (bag / "metadata.yaml").read_text() == good
    (bag / "metadata.yaml").unlink()
    assert main(["bag", "reindex", str(bag)]) == 0
    assert "was missing" in capsys.readouterr().out
    assert (bag / "metadata.yaml").read_text() == good
    assert (bag / "closed_0.mcap").read_bytes() == original
    assert sorted(p.name for p in bag.iterdir()) == ["closed_0.mcap", "metadata.yaml"]


def bad_inputs(root: Path) -> dict[str, tuple[Path, str]]:
    (root / "empty").mkdir()
    (root / "garbage.mcap").write_bytes(b"not an mcap file at all" * 20)
    (root / "garbage_dir").mkdir()
    (root / "garbage_dir" / "garbage_dir_0.mcap").write_bytes(b"\x00\x01garbage" * 50)
    (root / "header_cut").mkdir()
    (root / "header_cut" / "x_0.mcap").write_bytes(b"\x89MCAP0\r\n\x01\x31\x00\x00")
    (root / "meta_only").mkdir()
    (root / "meta_only" / "metadata.yaml").write_text("rosbag2_bagfile_information: [\n")
    return {
        "missing": (root / "nope", "no such directory or file"),
        "empty": (root / "empty", "no .mcap file in the directory"),
        "garbage file": (root / "garbage.mcap", "not an MCAP file"),
        "garbage in a bag dir": (root / "garbage_dir", "not an MCAP file"),
        "cut inside the header record": (root / "header_cut", "ends inside a record"),
        "metadata.yaml alone": (root / "meta_only", "no .mcap file in the directory"),
    }


def test_bad_input_is_one_error_line_and_exit_2(tmp_path):
    for what, (path, expected) in bad_inputs(tmp_path).items():
        for action in ("info", "reindex"):
            code, out, err = rig("bag", action, str(path))
            if action == "reindex" and what == "garbage file":
                expected_here = "is a file; give the bag directory"
            else:
                expected_here = expected
            assert code == 2, (what, action, out, err)
            assert "Traceback" not in err, (what, action, err)
            errors = [line for line in err.splitlines() if "error:" in line]
            assert len(errors) == 1 and errors[0].startswith(f"rig bag {action}: error: "), \
                (what, action, err)
            assert expected_here in errors[0], (what, action, err)
