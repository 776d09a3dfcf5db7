"""Every parameter of the speed node has a bound; a bad one is named with its value."""

import pytest

from rig_nodes.errors import RigError
from rig_nodes.nodes.speed_params import parse_params
from rig_nodes.parameters import SPEED_COMMAND

# The parameter file holds every parameter but `peers`, which the launch gives.
DEFAULTS = {name: default for name, default in SPEED_COMMAND.defaults().items()
            if name != "peers"}


def test_defaults_are_valid_and_match_the_parameter_file():
    import yaml

    from rig_nodes.paths import CONFIG_DIR
    p = parse_params(DEFAULTS)
    assert p.publish_rate_hz == 100.0 and p.max_command_rate_hz == 50.0
    in_file = yaml.safe_load((CONFIG_DIR / "speed_node.yaml").read_text())
    assert in_file["/**"]["ros__parameters"] == DEFAULTS


@pytest.mark.parametrize("name, value, allowed", [
    ("publish_rate_hz", 0.5, ">= 1 and <= 1000 (Hz)"),
    ("publish_rate_hz", 5000, ">= 1 and <= 1000 (Hz)"),
    ("publish_rate_hz", "fast", ">= 1 and <= 1000 (Hz)"),
    ("state_rate_hz", 0.0, ">= 0.1 and <= 100 (Hz)"),
    ("state_rate_hz", 101.0, ">= 0.1 and <= 100 (Hz)"),
    ("feedback_rate_hz", float("inf"), ">= 0.1 and <= 100 (Hz)"),
    ("default_rate_rpm_s", -1.0, "> 0 (r/min/s)"),
    ("hp_ratio", 0.0, "must not be 0 (-10..10; negative: counter-rotating HP)"),
    ("hp_ratio", 1e9, ">= -10 and <= 10 (HP/LP speed ratio; negative: counter-rotating HP)"),
    ("hp_ratio", -11.0, ">= -10 and <= 10 (HP/LP speed ratio"),
    ("hp_ratio", True, ">= -10 and <= 10"),
    ("max_command_rate_hz", 5000.0, ">= 1 and <= 1000 (Hz)"),
    ("diagnostics_period_s", 0.0, ">= 0.1 and <= 60 (s)"),
    ("diagnostics_period_s", 3600.0, ">= 0.1 and <= 60 (s)"),
    ("limits_file", 3, "must be a path"),
    ("limits_file", "x" * 5000, "must be a path (text of at most 4096 characters)"),
    ("schedules_dir", "/nonexistent/schedules", "must be an existing directory"),
    ("schedules_dir", ["a"], "must be a path"),
])
def test_each_bad_parameter_is_named_with_its_value_and_bound(name, value, allowed):
    with pytest.raises(RigError) as err:
        parse_params({**DEFAULTS, name: value})
    message = str(err.value)
    assert message.startswith(f"{name} = ") and allowed in message
    assert "\n" not in message and len(message) < 300
