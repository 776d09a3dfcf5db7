"""One reader for files and inline goals: `rig schedule --check FILE` and the node's
inline-goal path (SpeedController.run_yaml, what RunSchedule's `yaml` reaches) give the
same verdict, with the same reason, for the same text; files that are not schedules are
one clear line that never quotes them."""

import os
import re

import pytest

from rig_nodes.cli import main
from rig_nodes.cli.schedule import goal_fields, with_name
from rig_nodes.schedule import SpeedController, load_limits, parse_schedule

SEG = "{kind: ramp, to: 1000, rate: 100}"
GOOD = {
    "yaml 1.2 floats": "lp: {start: 3.0e2, segments: [{kind: ramp, to: 1.0e3, rate: 5.0e1}]}\n"
                       "hp: {ratio: 1.5e0}\n",
    "5.0e0 everywhere": "lp: {start: 300, segments: [{kind: hold, duration: 5.0e0}, " + SEG +
                        "]}\nhp: {ratio: 15e-1}\n",
    "named": "name: probe_1\nlp: {start: 300, segments: [" + SEG + "]}\nhp: {ratio: 1.5}\n",
    "block style": "lp:\n  start: 300\n  segments:\n    - kind: hold\n      duration: 2\n"
                   "hp:\n  table: [[0, 0], [6000, 9000]]\n",
    "independent hp": "lp: {start: 300, segments: [" + SEG + "]}\n"
                      "hp: {start: 450, segments: [{kind: ramp, to: 1500, rate: 150}]}\n",
    "anchors": "lp: {start: 300, segments: [&r {kind: hold, duration: 1}, *r]}\n"
               "hp: {ratio: 1.5}\n",
}
BAD = {   # schema, limits, YAML, not a schedule, bounds
    "string number": "lp: {start: '300', segments: [" + SEG + "]}\nhp: {ratio: 1.5}\n",
    "nan": "lp: {start: .nan, segments: [" + SEG + "]}\nhp: {ratio: 1.5}\n",
    "inf rate": "lp: {start: 300, segments: [{kind: ramp, to: 1000, rate: .inf}]}\n"
                "hp: {ratio: 1.5}\n",
    "over speed": "lp: {start: 300, segments: [{kind: ramp, to: 7.0e3, rate: 100}]}\n"
                  "hp: {ratio: 1.0}\n",
    "over rate": "lp: {start: 300, segments: [{kind: ramp, to: 1000, rate: 4.0e2}]}\n"
                 "hp: {ratio: 1.5}\n",
    "dwell in band": "lp: {start: 300, segments: [{kind: ramp, to: 3500, rate: 100}, "
                     "{kind: hold, duration: 10}, {kind: ramp, to: 300, rate: 100}]}\n"
                     "hp: {ratio: 1.5}\n",
    "ends in band": "lp: {start: 300, segments: [{kind: ramp, to: 3.5e3, rate: 100}]}\n"
                    "hp: {ratio: 1.5}\n",
    "unknown key": "lp: {start: 300, segments: [" + SEG + "]}\nhp: {ratio: 1.5}\nspeed: 3\n",
    "malformed": "lp: {start: 300, segments: [" + SEG + "\nhp: {ratio: 1.5}\n",
    "two documents": "lp: {start: 300}\n---\nhp: {ratio: 1.5}\n",
    "a list": "- lp\n- hp\n",
    "a text": "root:x:0:0:root:/root:/bin/bash\ndaemon:x:1:1:daemon:/usr/sbin\n",
    "empty": "  \n# nothing\n",
    "python tag": "lp: !!python/object/apply:os.system ['true']\nhp: {ratio: 1.5}\n",
    "control bytes": "lp: {start: 300}\x00\x01\nhp: {ratio: 1.5}\n",
    "bad repeat": "lp: {start: 300, segments: [{kind: sequence, repeat: 1.0e5, segments: [" + SEG +
                  "]}]}\nhp: {ratio: 1.5}\n",
    "too large": "lp: {start: 300, segments: [" + SEG + "]}\nhp: {ratio: 1.5}\n#" + "x" * 70000,
}
TEXTS = {**GOOD, **BAD}


def cli_verdict(path, capsys):
    """(ok, reason) of `rig schedule --check FILE`, the reason without the file's prefix."""
    code = main(["schedule", "--check", str(path)])
    out, err = capsys.readouterr()
    if code == 0:
        return True, out.splitlines()[0]
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err, err
    assert err.startswith("rig schedule: error: "), err
    # schema errors name the file, limit errors the schedule (its name: the file's stem)
    reason = err[len("rig schedule: error: "):].strip()
    return False, re.sub(rf"^(schedule file {re.escape(repr(str(path)))}|schedule 'probe'): ",
                         "", reason)


def node_verdict(text):
    """(ok, reason) of the inline goal on an idle node at 0 r/min."""
    c = SpeedController(load_limits())
    out = c.run_yaml(text, now=0.0)
    if out.accepted:
        return True, out.message
    reason = re.sub(r"^(inline schedule|schedule '[^']*'): rejected: (inline YAML: )?", "",
                    out.message)
    return False, reason


@pytest.mark.parametrize("key", list(TEXTS))
def test_cli_check_and_node_give_the_same_verdict(key, tmp_path, capsys):
    text = TEXTS[key]
    path = tmp_path / "probe.yaml"
    path.write_text(text)
    cli_ok, cli_reason = cli_verdict(path, capsys)
    node_ok, node_reason = node_verdict(text)
    assert cli_ok == node_ok, (cli_reason, node_reason)
    if not cli_ok:
        assert cli_reason == node_reason
        assert "root:x" not in cli_reason and "/bin/bash" not in cli_reason
    assert cli_ok == (key in GOOD)


@pytest.mark.parametrize("key", list(GOOD))
def test_the_file_rig_schedule_sends_is_the_schedule_it_checked(key, tmp_path):
    path = tmp_path / "probe.yaml"
    path.write_text(TEXTS[key])
    name, text, label = goal_fields(str(path))
    assert name == "" and label == ("probe_1" if key == "named" else "probe")
    sent = parse_schedule(text)                       # what the node reads
    local = parse_schedule(TEXTS[key], "probe")
    assert sent.name == label
    assert sent.lp.times == local.lp.times and sent.lp.rpm == local.lp.rpm
    assert sent.hp.rpm == local.hp.rpm
    assert text.endswith(TEXTS[key])                  # the file's own text, at most a name added


def test_a_name_is_only_added_when_it_keeps_the_schedule():
    flow = "{lp: {start: 300, segments: [" + SEG + "]}, hp: {ratio: 1.5}}"
    assert with_name(flow, "x") == flow               # cannot prepend to a flow mapping
    assert with_name(TEXTS["named"], "other") == TEXTS["named"]
    assert with_name(TEXTS["block style"], "x").startswith('name: "x"\nlp:')


def test_a_binary_file_is_one_error_line(tmp_path, capsys):
    path = tmp_path / "image.yaml"
    path.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR" + bytes(range(256)))
    for argv in (["schedule", "--check", str(path)], ["schedule", str(path)]):
        assert main(argv) == 2
        out, err = capsys.readouterr()
        assert err == (f"rig schedule: error: schedule file {str(path)!r}: not a schedule: "
                       "binary data (not UTF-8 text at byte 0); a schedule is a YAML text file\n")


def test_a_symlink_to_a_file_outside_is_never_quoted(tmp_path, capsys):
    outside = tmp_path / "elsewhere" / "secret.txt"
    outside.parent.mkdir()
    outside.write_text("the-first-line-of-a-private-file\nand more\n")
    schedules = tmp_path / "schedules"
    schedules.mkdir()
    (schedules / "leak.yaml").symlink_to(outside)
    link = tmp_path / "link.yaml"
    link.symlink_to(outside)
    assert main(["schedule", "--check", str(link)]) == 2
    err = capsys.readouterr().err
    assert "not a schedule: the YAML is a text string, expected a mapping" in err
    assert "private" not in err
    # by name (what any node on the graph may send): not even read
    c = SpeedController(load_limits(), schedules_dir=schedules)
    out = c.run_named("leak", now=0.0)
    assert not out.accepted and "leads outside" in out.message and "private" not in out.message
    assert os.path.realpath(schedules / "leak.yaml") == str(outside)
