"""$(...) substitutions of launch files: grammar (launch's grammar.lark), evaluation, errors."""

from __future__ import annotations

from pathlib import Path

import pytest

from rig_nodes.errors import ConfigError
from rig_nodes.launch.packages import find_package_share
from rig_nodes.launch.substitutions import (
    Substitution,
    SubstitutionContext,
    SubstitutionSyntaxError,
    evaluate,
    parse_template,
    substitute,
)
from rig_nodes.paths import REPO_ROOT

LAUNCH_FILE = Path("/data/launch/demo.launch.yaml")


def context(variables=None, environ=None) -> SubstitutionContext:
    environ = {} if environ is None else environ
    return SubstitutionContext(variables=variables or {}, environ=environ,
                               launch_file=LAUNCH_FILE,
                               find_package_share=lambda p: find_package_share(p, environ))


def ev(text: str, **kw) -> str:
    return evaluate(parse_template(text), context(**kw))


def test_template_splits_text_and_substitutions():
    assert parse_template("a$(var x)b") == ("a", Substitution("var", (("x",),)), "b")
    assert parse_template("") == ()
    assert parse_template("$(dirname)") == (Substitution("dirname", ()),)
    # An argument is itself a template: text and substitutions side by side.
    assert parse_template("$(env A pre$(var v)post)") == (
        Substitution("env", (("A",), ("pre", Substitution("var", (("v",),)), "post"))),)


def test_literal_dollar_escapes_and_quotes_outside_substitutions():
    assert ev("cost $5 and 100%") == "cost $5 and 100%"
    assert ev(r"\$(var x) stays") == "$(var x) stays"
    assert ev("it's \"quoted\"") == "it's \"quoted\""


def test_var_env_optenv_nested_and_quoted_arguments():
    variables = {"which": "rate", "rate": "2.5"}
    environ = {"HOME": "/home/op"}
    assert ev("$(var $(var which))", variables=variables) == "2.5"
    assert ev("$(env HOME)/bags", environ=environ) == "/home/op/bags"
    assert ev("$(env NOPE 'a b (c)')", environ=environ) == "a b (c)"
    assert ev('$(env NOPE "x y")') == "x y"
    assert ev("[$(optenv NOPE)]") == "[]"
    assert ev("$(optenv NOPE dflt)") == "dflt"
    assert ev("$(optenv HOME dflt)", environ=environ) == "/home/op"


def test_dirname_and_filename_are_the_current_launch_file():
    assert ev("$(dirname)/x.yaml") == "/data/launch/x.yaml"
    assert ev("$(filename)") == str(LAUNCH_FILE)


def test_find_pkg_share_rig_bringup_is_the_checkout_and_others_use_the_ament_index(tmp_path):
    assert ev("$(find-pkg-share rig_bringup)/config/simulator.yaml") == \
        str(REPO_ROOT / "config" / "simulator.yaml")
    prefix = tmp_path / "install"
    marker = prefix / "share" / "ament_index" / "resource_index" / "packages" / "demo_pkg"
    marker.parent.mkdir(parents=True)
    marker.write_text("")
    environ = {"AMENT_PREFIX_PATH": f"/nonexistent:{prefix}"}
    assert ev("$(find-pkg-share demo_pkg)", environ=environ) == str(prefix / "share" / "demo_pkg")
    with pytest.raises(ValueError, match="'other_pkg' is not in the ament index"):
        ev("$(find-pkg-share other_pkg)", environ=environ)


@pytest.mark.parametrize("text, message", [
    ("$(var missing)", r"launch configuration 'missing' is not set .*set here: a"),
    ("$(env NOT_SET_ANYWHERE)", "environment variable 'NOT_SET_ANYWHERE' is not set"),
    ("$(eval 1+1)", r"\$\(eval\) is not supported by rig launch \(supported: \$\(var\), "
                    r"\$\(env\)"),
    ("$(var a b)", r"\$\(var\) takes 1 argument\(s\), got 2"),
    ("$(dirname x)", r"\$\(dirname\) takes 0 argument\(s\), got 1"),
])
def test_evaluation_errors_say_what_is_wrong(text, message):
    with pytest.raises(ValueError, match=message):
        ev(text, variables={"a": "1"})


@pytest.mark.parametrize("text, message", [
    ("$(var x", r"'\$\(var' at character 1 is not closed"),
    ("ab$(", r"'\$\(' at character 3 must be followed by a substitution name"),
    ("$(env  X)", "empty argument at character 7"),
    ("$(env 'X)", "quote ' opened in a substitution argument is not closed"),
    ("$(var\tx)", r"unexpected '\\t' at character 6"),
])
def test_syntax_errors_give_the_character(text, message):
    with pytest.raises(SubstitutionSyntaxError, match=message):
        parse_template(text)


def test_substitute_names_the_place_the_field_and_the_text():
    with pytest.raises(ConfigError) as info:
        substitute("$(var nope)", context(), "a.launch.yaml:7", "launch[2].node.name")
    assert str(info.value).startswith(
        "a.launch.yaml:7: launch[2].node.name = '$(var nope)': launch configuration 'nope'")
