"""`rig compare` refuses what it cannot compare with one line naming the input (exit 2)."""

import json
import subprocess

import pytest
from campaign_files import RIG


def compare(cwd, *argv):
    return subprocess.run([RIG, "compare", *map(str, argv)], cwd=cwd, capture_output=True,
                          text=True, timeout=300, check=False)


@pytest.fixture
def campaign_dir(tmp_path):
    d = tmp_path / "camp"
    d.mkdir()
    (d / "campaign.json").write_text(json.dumps({"name": "x", "kind": "run", "cases": 2}))
    row = {"case": 0, "name": "a", "status": "succeeded", "bag": ""}
    (d / "cases.jsonl").write_text(json.dumps({"fingerprint": "f", "row": row}) + "\n")
    return d


@pytest.mark.parametrize("inputs, words", [
    (["only_one"], ["inputs = '1 given'", "2..12"]),
    (["nowhere", "nowhere2"], ["input = 'nowhere'", "no such bag"]),
    (["{camp}#7", "{camp}#0"], ["no finished case 7", "cases 0..1"]),
    (["{camp}#0", "{camp}#0"], ["kept no bag", "keep_bags: true"]),
])
def test_bad_inputs_are_one_line(tmp_path, campaign_dir, inputs, words):
    argv = [x.format(tmp=tmp_path, camp=campaign_dir) for x in inputs]
    proc = compare(tmp_path, *argv, "--out", tmp_path / "out")
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    for w in words:
        assert w in proc.stderr, proc.stderr
