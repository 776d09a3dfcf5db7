"""config/rotor.yaml: every bad input is rejected with the key, the value and the range."""

import copy
import math

import pytest

from rig_nodes.errors import ConfigError
from rig_nodes.model.config import load_rotor_config, rotor_config_from_dict, write_with_values
from rig_nodes.paths import DEFAULT_ROTOR_CONFIG
from rig_nodes.validation import load_yaml


@pytest.fixture(scope="module")
def raw():
    return load_yaml(DEFAULT_ROTOR_CONFIG)


def broken(raw, path, value=None, delete=False):
    data = copy.deepcopy(raw)
    node = data
    for key in path[:-1]:
        node = node[key]
    if delete:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return data


@pytest.mark.parametrize("path,value,expected", [
    (("discs", "D1", "mass", "value"), -3.0, "discs.D1.mass.value = -3.0: must be a finite number >= 0.001 and <= 10000 (kg)"),
    (("discs", "D3", "polar_inertia", "value"), 0.0, "discs.D3.polar_inertia.value = 0.0: must be a finite number >= 1e-07 and <= 100000 (kg*m^2)"),
    (("supports", "B3", "ky", "value"), math.nan, "supports.B3.ky.value = nan: must be a finite number >= 1000 and <= 1e+10 (N/m)"),
    (("supports", "B5", "cz", "value"), -1.0, "supports.B5.cz.value = -1.0: must be a finite number >= 0 and <= 1e+06 (N*s/m)"),
    (("inter_shaft_bearing", "B4", "k_theta", "value"), "stiff", "inter_shaft_bearing.B4.k_theta.value = 'stiff'"),
    (("flexible_shafts", "lpt_shaft", "EI", "unit"), "N*mm^2", "flexible_shafts.lpt_shaft.EI.unit = 'N*mm^2': must be 'N*m^2'"),
    (("speed_ratio", "value"), math.inf, "speed_ratio.value = inf: must be a finite number >= -10 and <= 10 (1)"),
    (("speed_ratio", "value"), 0.05, "speed_ratio.value = 0.05: must be -10..-0.1 or 0.1..10 (1)"),
    (("discs", "D2", "x", "value"), 1.3, "discs.D2.x.value = 1.3: the disc of flexible_shafts.lpt_shaft must lie strictly between the B2 plane (0.45 m) and the B5 plane (1.25 m)"),
    (("connectors", "coupling", "end2", "x", "value"), 0.1, "connectors.coupling.end2.x = 0.1: must be greater than end1's x (0.2 m)"),
    (("connectors", "coupling", "end2", "disc"), "D3", "connectors.coupling.end2.disc = 'D3': must be on the LP rotor like end1 (D1)"),
    (("connectors", "hp_shaft", "end1", "disc"), "D9", "connectors.hp_shaft.end1.disc = 'D9': must be one of D1, D2, D3, D4"),
    (("supports", "B3", "disc"), "D7", "supports.B3.disc = 'D7': must be one of D1, D2, D3, D4"),
    (("inter_shaft_bearing", "B4", "hp_disc"), "D2", "inter_shaft_bearing.B4.hp_disc = 'D2': must be a disc of the HP rotor (D3, D4); D2 is on the LP rotor"),
    (("flexible_shafts", "lpt_shaft", "end_support", ), "B9", "flexible_shafts.lpt_shaft.end_support = 'B9': must be one of B1, B2, B3, B5"),
    (("flexible_shafts", "lpt_shaft", "start_support", ), "B3", "flexible_shafts.lpt_shaft.start_support = 'B3': must support the LP rotor"),
    (("discs", "D3", "rotor"), "IP", "discs.D3.rotor = 'IP': must be one of LP, HP"),
    (("probes", 0, "disc"), "D7", "probes[0].disc = 'D7': must be one of D1, D2, D3, D4"),
    (("unbalance", 1, "amount", "value"), -1e-4, "unbalance[1].amount.value = -0.0001"),
])
def test_bad_values_are_named(raw, path, value, expected):
    with pytest.raises(ConfigError) as err:
        rotor_config_from_dict(broken(raw, path, value))
    assert expected in str(err.value)


def test_unknown_and_missing_keys(raw):
    with pytest.raises(ConfigError, match=r"discs\.D1\.masss: unknown key; allowed keys here: rotor, x, mass"):
        rotor_config_from_dict(broken(raw, ("discs", "D1", "masss"), {"value": 1, "unit": "kg"}))
    with pytest.raises(ConfigError, match=r"supports\.B2\.kz: missing key"):
        rotor_config_from_dict(broken(raw, ("supports", "B2", "kz"), delete=True))
    with pytest.raises(ConfigError, match=r"^speed_ratio: missing key"):
        rotor_config_from_dict(broken(raw, ("speed_ratio",), delete=True))
    with pytest.raises(ConfigError, match=r"^gearbox: unknown key"):
        rotor_config_from_dict(broken(raw, ("gearbox",), {}))


def test_malformed_file_names_file_and_line(tmp_path):
    bad = tmp_path / "rotor.yaml"
    bad.write_text("speed_ratio: {value: 1.5\ndiscs: [\n")
    with pytest.raises(ConfigError, match=r"rotor\.yaml.*malformed YAML at line \d+"):
        load_rotor_config(bad)
    with pytest.raises(ConfigError, match="cannot be read"):
        load_rotor_config(tmp_path / "missing.yaml")


def test_every_parameter_states_unit_and_meaning(raw):
    def walk(node, where):
        if isinstance(node, dict) and "value" in node:
            assert node.get("unit") and node.get("meaning"), where
        elif isinstance(node, dict):
            for k, val in node.items():
                walk(val, f"{where}.{k}")
        elif isinstance(node, list):
            for i, val in enumerate(node):
                walk(val, f"{where}[{i}]")
    walk(raw, "")


def test_write_back_keeps_comments_and_changes_only_the_values(tmp_path):
    out = tmp_path / "rotor.yaml"
    write_with_values(DEFAULT_ROTOR_CONFIG, out, {("supports", "B3", "ky", "value"): 1.5e6})
    before, after = DEFAULT_ROTOR_CONFIG.read_text().splitlines(), out.read_text().splitlines()
    changed = [(a, b) for a, b in zip(before, after) if a != b]
    assert len(before) == len(after) and len(changed) == 1
    assert load_rotor_config(out).supports["B3"].ky == 1.5e6
    assert load_rotor_config(out).supports["B3"].kz == load_rotor_config().supports["B3"].kz
