"""The rig's one YAML reader (rig_nodes.yaml_text): every file or text that is not a
checked YAML value of sane size is one ConfigError line that names the source, says
what is wrong and what is allowed, and never quotes the content; and every entry point
that reads YAML (rotor config, schedule file and goal, speed limits, launch file, other
config files) goes through it."""

import os
import re

import pytest
import yaml

import rig_nodes.yaml_text as yt
from rig_nodes.errors import ConfigError
from rig_nodes.launch import read_launch_file
from rig_nodes.model.config import load_rotor_config
from rig_nodes.schedule import load_limits, load_schedule, parse_schedule
from rig_nodes.validation import load_yaml, parse_yaml
from rig_nodes.yaml_text import YamlSpec, parse_text, read_text, read_yaml

SPEC = YamlSpec(kind="test file", noun="a test file", max_bytes=16384, max_values=1000,
                expected="a mapping with x")
SECRET = "do-not-quote-me"


def bomb(levels: int = 9) -> str:
    """Nine aliases of the level below, `levels` deep: 9^levels values in ~1 KiB."""
    lines = [f"l0: &l0 [{SECRET}, 1, 1, 1, 1, 1, 1, 1, 1]"]
    for k in range(1, levels + 1):
        lines.append(f"l{k}: &l{k} [" + ", ".join([f"*l{k - 1}"] * 9) + "]")
    return "\n".join(lines) + "\n"


def bomb_values(levels: int = 9) -> int:
    """Values of bomb() with every alias use counted: the root and its lists."""
    sizes = [10]
    for _ in range(levels):
        sizes.append(1 + 9 * sizes[-1])
    return 1 + sum(sizes)


# name -> (file content, fragment of the one error line)
FILES = {
    "binary": (b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR" + SECRET.encode() + bytes(range(256)),
               "not a test file: binary data (not UTF-8 text at byte 0); a test file is a "
               "YAML text file"),
    "nul byte first": (b"\x00" + SECRET.encode() + b"\xff",
                       "binary data (a NUL byte at offset 0)"),
    "control byte first": (b"x: 1\n\x1a" + SECRET.encode() + b"\xff",
                           "binary data (control byte 0x1a at offset 5)"),
    "not UTF-8": (f"x: {SECRET} \u00e4\n".encode("latin-1"),
                  f"not UTF-8 text (byte 0xe4 at offset {len(SECRET) + 4}); a test file is a "
                  "YAML text file in UTF-8"),
    "UTF-16": ("x: 1\n".encode("utf-16"), "binary data (not UTF-8 text at byte 0)"),  # NULs
    "NUL in UTF-8 text": (f"x: {SECRET}\x00\n".encode(),
                          f"binary data (control character 0x00 at character {len(SECRET) + 3})"),
    "bell": (f"x: \x07{SECRET}\n".encode(), "binary data (control character 0x07 at character 3)"),
    "DEL": (f"x: \x7f{SECRET}\n".encode(), "control character 0x7f at character 3"),
    "C1 control": (f"x: \u009b{SECRET}\n".encode(), "control character 0x9b at character 3"),
    "non-character": (f"x: \ufffe{SECRET}\n".encode(), "binary data (character U+FFFE at "
                                                       "character 3)"),
    "empty": (b"", "empty; expected a mapping with x"),
    "blank": (b" \n\t\n\r\n", "empty; expected a mapping with x"),
    "comments only": (f"# {SECRET}\n".encode(), "no YAML content (only comments or blank "
                                                "lines); expected a mapping with x"),
    "too large": (f"x: {SECRET}\n#".encode() + b"y" * 16384 + b"\n",
                  f"{16384 + len(SECRET) + 6} bytes; a test file is at most 16384 bytes (16 "
                  "KiB), refused unread"),
    "deep lists": (b"x: " + b"[" * 3000 + b"]" * 3000 + b"\n", "nested too deeply to be a "
                                                               "test file"),
    "deep mappings": (b"x: " + b"{a: " * 3000 + b"1" + b"}" * 3000 + b"\n",
                      "nested too deeply to be a test file"),
    "alias bomb": (bomb().encode(), f"more than 1000 YAML values: expands to {bomb_values():.3g} "
                                    "values through YAML aliases; at most 1000"),
    "many values": (("x: [" + ", ".join(["1"] * 1200) + "]\n").encode(),
                    "more than 1000 YAML values: holds 1202 values; at most 1000"),
    "long integer": (b"x: [1, 2]\ny: 1" + b"7" * 4400 + b"\n",
                     "unreadable value at line 2, column 4 (Exceeds the limit (4300 digits)"),
    "impossible date": (b"x: 2024-02-30\n", "unreadable value at line 1, column 4 (day is out "
                                            "of range for month)"),
    "a list": (f"- {SECRET}\n- b\n".encode(), "not a test file: the YAML is a list, expected a "
                                              "mapping with x"),
    "a text": (f"{SECRET}:x:0:0:root:/root:/bin/bash\nmore:x:1\n".encode(),
               "not a test file: the YAML is a text string, expected a mapping with x"),
    "a number": (b"42\n", "the YAML is a number"),
    "null": (b"~\n", "the YAML is empty (null)"),
    "a set": (f"!!set {{{SECRET}, b}}\n".encode(), "the YAML is a set"),
    "duplicate key": (f"x: 1\n{SECRET}: 2\nx: 3\n".encode(),
                      "key 'x' at line 3 appears twice in one mapping (first at line 1); a key "
                      "may appear once per mapping"),
    "nested duplicate key": (b"x:\n  a: 1\n  b: {c: 1, c: 2}\n",
                             "key 'c' at line 3 appears twice in one mapping (first at line 3)"),
    "duplicate by value": (b"x: {1: a, 1.0: b}\n", "key 1.0 at line 1 appears twice"),
    "malformed": (f"x: [{SECRET}\ny: 2\n".encode(), "malformed YAML at line 2, column 2: "),
    "two documents": (b"x: 1\n---\nx: 2\n", "malformed YAML at line 2, column 1: but found "
                                            "another document"),
    "long alias name": (("x: *" + "s" * 500 + "\n").encode(),
                        "malformed YAML at line 1, column 4: found undefined alias 'sss"),
    "python tag": (b"x: !!python/object/apply:os.system ['true']\n",
                   "malformed YAML at line 1, column 4: could not determine a constructor"),
}


def one_line(exc: pytest.ExceptionInfo, source: str) -> str:
    text = str(exc.value)
    assert "\n" not in text and len(text) < 300, text
    assert text.startswith(source + ": "), text
    assert SECRET not in text and not re.search(r"(.)\1{80}", text), text
    return text


def file_error(tmp_path, content: bytes) -> tuple[str, str]:
    """(the one error line of a file holding `content`, the file's name in it)."""
    path = tmp_path / "in.yaml"
    path.write_bytes(content)
    with pytest.raises(ConfigError) as exc:
        read_yaml(path, SPEC)
    source = f"test file {str(path)!r}"
    return one_line(exc, source), source


def utf8(content: bytes) -> bool:
    try:
        content.decode("utf-8")
        return True
    except UnicodeDecodeError:
        return False


@pytest.mark.parametrize("name", FILES)
def test_a_file_that_is_not_a_checked_mapping_is_one_line(tmp_path, name):
    content, expected = FILES[name]
    assert expected in file_error(tmp_path, content)[0]


@pytest.mark.parametrize("name", [name for name, (content, _) in FILES.items() if utf8(content)])
def test_a_text_gets_the_verdict_of_the_same_file(tmp_path, name):
    content = FILES[name][0]
    text, source = file_error(tmp_path, content)
    with pytest.raises(ConfigError) as from_text:
        parse_text(content.decode("utf-8"), SPEC, "inline YAML")
    assert str(from_text.value) == "inline YAML: " + text.removeprefix(source + ": ")


def test_a_good_file(tmp_path):
    path = tmp_path / "good.yaml"
    path.write_text("# a comment\nx: 5.0e0\ny: 1e-4\nz: [&r {a: 1}, *r]\n"
                    "base: &base {k: 1, m: 2}\nmerged: {<<: *base, m: 3}\n"
                    "when: 2024-02-29\nname: \u00e4\u00df\u00b5 \U0001f680\n")
    data = read_yaml(path, SPEC)
    assert data["x"] == 5.0 and isinstance(data["x"], float)
    assert data["y"] == 1e-4 and isinstance(data["y"], float)       # YAML 1.2 numbers
    assert data["z"] == [{"a": 1}, {"a": 1}]
    assert data["merged"] == {"k": 1, "m": 3}       # a merge key is no duplicate
    assert data["name"] == "\u00e4\u00df\u00b5 \U0001f680"
    assert read_text(path, SPEC) == path.read_text()
    assert parse_yaml("x: 5.0e0\ny: 1e-4\nz: 1.5\n") == {"x": 5.0, "y": 1e-4, "z": 1.5}


def test_bounds_are_exact_and_in_utf8_bytes(tmp_path):
    text = "x: 1\n#" + "y" * (16384 - 7) + "\n"
    assert len(text.encode()) == 16384 and parse_text(text, SPEC, "t") == {"x": 1}
    with pytest.raises(ConfigError, match="^t: 16385 bytes; a test file is at most 16384"):
        parse_text(text.replace("y", "\u00e9", 1), SPEC, "t")          # é is 2 bytes
    values = "x: [" + ", ".join(["1"] * 998) + "]\n"                   # root + list + 998
    assert len(parse_text(values, SPEC, "t")["x"]) == 998
    with pytest.raises(ConfigError, match="more than 1000 YAML values: holds 1001"):
        parse_text(values.replace("[", "[1, "), SPEC, "t")


def test_a_too_large_file_is_refused_unread(tmp_path, monkeypatch):
    path = tmp_path / "huge.yaml"
    with open(path, "wb") as f:
        f.truncate(1 << 40)                    # 1 TiB, sparse
    def no_reading(*args, **kwargs):
        raise AssertionError("read a file over the size bound")
    monkeypatch.setattr(yt.os, "fdopen", no_reading)
    with pytest.raises(ConfigError) as exc:
        read_yaml(path, SPEC)
    assert f"{1 << 40} bytes; a test file is at most 16384 bytes (16 KiB), refused unread" in \
        one_line(exc, f"test file {str(path)!r}")


def test_a_too_large_text_is_refused_unparsed():
    class NoParsing(yt.Yaml12Loader):
        def __init__(self, text):
            raise AssertionError("parsed a text over the size bound")
    with pytest.raises(ConfigError, match=r"^goal: 5000000 bytes; a test file is at most 16384"):
        parse_text("x" * 5_000_000, YamlSpec(**{**SPEC.__dict__, "loader": NoParsing}), "goal")


def test_what_is_not_a_regular_file(tmp_path):
    with pytest.raises(ConfigError) as exc:
        read_yaml(tmp_path, SPEC)
    assert "not a regular file" in one_line(exc, f"test file {str(tmp_path)!r}")
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)                            # opened without blocking, never read
    with pytest.raises(ConfigError, match="not a regular file"):
        read_yaml(fifo, SPEC)
    missing = tmp_path / "missing.yaml"
    with pytest.raises(ConfigError, match=r"cannot be read \(No such file or directory\)$"):
        read_yaml(missing, SPEC)
    with pytest.raises(ConfigError, match=r"^t: not text \(bytes\)"):
        parse_text(b"x: 1", SPEC, "t")


def test_a_mapping_is_optional_and_the_wording_the_callers():
    anything = YamlSpec(**{**SPEC.__dict__, "mapping": False})
    assert parse_text("- a\n- 5.0e0\n", anything, "t") == ["a", 5.0]
    assert parse_text("just text\n", anything, "t") == "just text"
    worded = YamlSpec(**{**SPEC.__dict__, "wording": {
        "not_mapping": "{file}:1: holds {node_kind}, must be {expected}"}})
    with pytest.raises(ConfigError, match=r"^a\.yaml:1: holds list, must be a mapping with x$"):
        parse_text("- a\n", worded, "t", file="a.yaml")


def test_a_build_step_gets_the_checked_node_and_its_errors_are_one_line():
    def positions(loader, root):
        return {k.value: k.start_mark.line + 1 for k, _ in root.value}
    assert parse_text("a: 1\nb: 2\n", SPEC, "t", build=positions) == {"a": 1, "b": 2}

    def refuses(loader, root):
        raise ConfigError("t:2: b: not allowed")
    with pytest.raises(ConfigError, match="^t:2: b: not allowed$"):
        parse_text("a: 1\nb: 2\n", SPEC, "t", build=refuses)

    def recurses(loader, root):
        return recurses(loader, root)
    with pytest.raises(ConfigError, match="^t: nested too deeply"):
        parse_text("a: 1\n", SPEC, "t", build=recurses)
    # PyYAML's own loader (YAML 1.1, as ros2 launch): 1e-4 stays a string
    safe = YamlSpec(**{**SPEC.__dict__, "loader": yaml.SafeLoader})
    assert parse_text("x: 1e-4\n", safe, "t") == {"x": "1e-4"}
    assert parse_text("x: 1e-4\n", SPEC, "t") == {"x": 1e-4}


# --- every entry point that reads YAML ------------------------------------------------------

def _rotor(path):
    return load_rotor_config(path)


def _schedule_file(path):
    return load_schedule(str(path))


def _schedule_goal(path):
    return parse_schedule(path.read_bytes().decode("utf-8", "replace"))


def _speed_limits(path):
    return load_limits(path)


def _launch(path):
    return read_launch_file(path)


def _config_file(path):        # e.g. a node's parameter file, read by a test or a script
    return load_yaml(path, "parameter")


ENTRY_POINTS = {  # name -> (reader, start of its one line, bound on values)
    "rotor config": (_rotor, "rotor config file {path!r}: ", 100_000),
    "schedule file": (_schedule_file, "schedule file {path!r}: ", 50_000),
    "schedule goal": (_schedule_goal, "inline YAML: ", 50_000),
    "speed limits": (_speed_limits, "speed limits file {path!r}: ", 50_000),
    "launch file": (_launch, "launch file {path!r}: ", 100_000),
    "parameter file": (_config_file, "parameter file {path!r}: ", 100_000),
}
BAD = {
    "binary": (b"\x89PNG\r\n\x1a\n\x00\x00" + SECRET.encode() + bytes(range(256)),
               "binary data ("),
    "alias bomb": (bomb().encode(), "through YAML aliases; at most "),
    "duplicate key": (f"lp: {{start: 300}}\n{SECRET}: 1\nlp: {{start: 400}}\n".encode(),
                      "'lp' at line 3 appears twice in one mapping (first at line 1)"),
}


@pytest.mark.parametrize("bad", BAD)
@pytest.mark.parametrize("entry", ENTRY_POINTS)
def test_every_entry_point_refuses_it_with_one_clear_line(tmp_path, entry, bad):
    reader, start, values = ENTRY_POINTS[entry]
    content, fragment = BAD[bad]
    if entry == "schedule goal" and bad == "binary":
        fragment = "binary data (control character 0x1a at character 6)"
    path = tmp_path / "in.yaml"
    path.write_bytes(content)
    with pytest.raises(ConfigError) as exc:
        reader(path)
    text = str(exc.value)
    assert "\n" not in text and len(text) < 300 and SECRET not in text, text
    if entry == "launch file" and bad == "duplicate key":      # launch errors are file:line
        assert text == (f"{path}:3: key 'lp' appears twice in one mapping (first at line 1)")
        return
    assert text.startswith(start.format(path=str(path))) and fragment in text, text
    if bad == "alias bomb":
        assert f"more than {values} YAML values" in text
