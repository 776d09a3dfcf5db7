"""Every parameter of config/rotor.yaml has a plausible physical range; every bad value,
key or file is one ConfigError naming the key, the value, the unit and the range.

The corpus runs through the loader directly (fast); test_cli_bad_input.py sends a
representative part of it through the real `rig` command.
"""

import copy
import math

import pytest

from rig_nodes.errors import ConfigError
from rig_nodes.model.config import load_rotor_config, rotor_config_from_dict
from rig_nodes.paths import DEFAULT_ROTOR_CONFIG
from rig_nodes.validation import load_yaml

# The ranges this file promises (low, high, unit; by the parameter's key). They are
# stated here independently of the code, as the specification the loader must meet.
RANGES = {
    "speed_ratio": (-10.0, 10.0, "1"),     # and |ratio| >= 0.1 (test below); < 0: counter-rotating
    "x": (0.0, 10.0, "m"), "x_c1": (0.0, 10.0, "m"), "x_c2": (0.0, 10.0, "m"),
    "x_start": (0.0, 10.0, "m"), "x_end": (0.0, 10.0, "m"),
    "mass": (1e-3, 1e4, "kg"),
    "diametral_inertia": (1e-7, 1e5, "kg*m^2"), "polar_inertia": (1e-7, 1e5, "kg*m^2"),
    "ky": (1e3, 1e10, "N/m"), "kz": (1e3, 1e10, "N/m"),
    "k_theta": (1.0, 1e9, "N*m/rad"),
    "cy": (0.0, 1e6, "N*s/m"), "cz": (0.0, 1e6, "N*s/m"),
    "EI": (1.0, 1e10, "N*m^2"),
    "amount": (0.0, 10.0, "kg*m"), "phase": (-360.0, 360.0, "deg"),
    "offset": (-2.0, 2.0, "m"),
    "E": (1e9, 1e13, "Pa"), "density": (1.0, 3e4, "kg/m^3"),
    "outer_diameter": (1e-3, 3.0, "m"), "inner_diameter": (0.0, 3.0, "m"),
    "stiffness_ratio_min": (1e-3, 1e3, "1"), "stiffness_ratio_max": (1e-3, 1e3, "1"),
    "lp_nodes": (2, 200, "1"), "hp_nodes": (2, 200, "1"), "reduction_modes": (0, 1000, "1"),
}
INTEGERS = {"lp_nodes", "hp_nodes", "reduction_modes"}
# Parameters that may be left out: a connector end's x is then the disc centre.
OPTIONAL = {"x": ("end1", "end2")}
OPEN = {"nu": (-1.0, 0.5)}                # Poisson's ratio: thermodynamic bounds, open


def leaves(node, path=()):
    """Paths of every {value, unit, meaning} parameter of a config."""
    if isinstance(node, dict) and "value" in node:
        yield path
    elif isinstance(node, dict):
        for k, val in node.items():
            yield from leaves(val, (*path, k))
    elif isinstance(node, list):
        for i, val in enumerate(node):
            yield from leaves(val, (*path, i))


def dotted(path) -> str:
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else p)
    return out


RAW = load_yaml(DEFAULT_ROTOR_CONFIG)
LEAVES = list(leaves(RAW))


def changed(path, edit):
    data = copy.deepcopy(RAW)
    node = data
    for key in path[:-1]:
        node = node[key]
    edit(node, path[-1])
    return data


def rejected(data) -> str:
    with pytest.raises(ConfigError) as err:
        rotor_config_from_dict(data)
    text = str(err.value)
    assert "\n" not in text and len(text) < 500
    return text


def out_of_range(key):
    """Values that must be refused for this key (below, above, not finite, absurd)."""
    if key in OPEN:
        low, high = OPEN[key]
        return [low, low - 1.0, high, 1.0, math.nan, math.inf, 1e300]
    low, high, _ = RANGES[key]
    below = [low - 1.0] if low <= 0 else [low / 10, 0.0, -low]
    above = [high + 1] if key in INTEGERS else [high * 10]
    return below + above + [math.nan, math.inf, -math.inf, 1e300, -1e300]


def test_every_parameter_has_a_stated_range():
    keys = {p[-1] for p in LEAVES}
    assert keys <= set(RANGES) | set(OPEN)
    assert len(LEAVES) > 80                       # discs, supports, FE sections, ...


@pytest.mark.parametrize("path", LEAVES, ids=dotted)
def test_each_parameter_refuses_values_out_of_its_range(path):
    key, where = path[-1], dotted(path)
    for value in out_of_range(key):
        def put(node, k, value=value):
            node[k]["value"] = value
        text = rejected(changed(path, put))
        assert text.startswith(f"{where}.value = {value!r}: must be "), (value, text)
        if key in OPEN:                   # (non-finite: the closed range is named)
            assert f"{OPEN[key][0]:g} and " in text and f" {OPEN[key][1]:g}" in text
        else:
            low, high, unit = RANGES[key]
            assert f">= {low:g} and <= {high:g} ({unit})" in text, text


@pytest.mark.parametrize("path", LEAVES, ids=dotted)
def test_each_parameter_refuses_wrong_types_units_and_keys(path):
    key, where = path[-1], dotted(path)
    node = RAW
    for k in path:
        node = node[k]
    unit = node["unit"]
    for value in ("12", True, None, [1.0], {"v": 1.0}):
        def put(node, k, value=value):
            node[k]["value"] = value
        assert rejected(changed(path, put)).startswith(f"{where}.value = {value!r}: must be")
    if key in INTEGERS:
        def put(node, k):
            node[k]["value"] = 2.5
        assert "must be an integer" in rejected(changed(path, put))

    def wrong_unit(node, k):
        node[k]["unit"] = "furlong"
    assert f"{where}.unit = 'furlong': must be {unit!r}" in rejected(changed(path, wrong_unit))

    def no_value(node, k):
        del node[k]["value"]
    assert rejected(changed(path, no_value)).startswith(f"{where}.value: missing key")

    def typo(node, k):
        node[k]["valeu"] = node[k]["value"]
    assert rejected(changed(path, typo)).startswith(f"{where}.valeu: unknown key")

    def bare_number(node, k):
        node[k] = node[k]["value"]
    assert rejected(changed(path, bare_number)).startswith(f"{where} = ")

    def missing(node, k):
        del node[k]
    if key in OPTIONAL and path[-2] in OPTIONAL[key]:
        cfg = rotor_config_from_dict(changed(path, missing))     # the disc centre
        c = cfg.connectors[path[1]]
        disc, x = (c.disc1, c.x1) if path[-2] == "end1" else (c.disc2, c.x2)
        assert x == cfg.discs[disc].x
    else:
        assert rejected(changed(path, missing)).startswith(f"{where}: missing key")


def test_values_at_the_ends_of_their_ranges_are_accepted():
    for path, value in [(("supports", "B3", "ky", "value"), 1e3),
                        (("supports", "B3", "ky", "value"), 1e10),
                        (("supports", "B5", "cz", "value"), 0.0),
                        (("supports", "B5", "cz", "value"), 1e6),
                        (("speed_ratio", "value"), 0.1), (("speed_ratio", "value"), 10.0),
                        (("speed_ratio", "value"), -0.1), (("speed_ratio", "value"), -10.0),
                        (("unbalance", 0, "amount", "value"), 0.0),
                        (("unbalance", 0, "phase", "value"), -360.0),
                        (("probes", 1, "offset", "value"), 2.0)]:
        def put(node, k, value=value):
            node[k] = value
        data = changed(path, put)
        rotor_config_from_dict(data)


def test_unknown_sections_and_keys_are_named():
    assert rejected(changed(("gearbox",), lambda n, k: n.__setitem__(k, {}))).startswith(
        "gearbox: unknown key")
    assert rejected(changed(("fe", "fit", "stiffness_ratio_mean"),
                            lambda n, k: n.__setitem__(k, {"value": 1.0, "unit": "1"}))
                    ).startswith("fe.fit.stiffness_ratio_mean: unknown key")
    # Any disc name is the user's; a new disc must be complete.
    assert rejected(changed(("discs", "D5"), lambda n, k: n.__setitem__(k, {}))).startswith(
        "discs.D5.rotor: missing key (required: rotor, x, mass")


def test_speed_ratio_closer_to_zero_than_a_tenth_is_refused_in_both_senses():
    for value in (0.0, 0.099, -0.099, 1e-300):
        text = rejected(changed(("speed_ratio", "value"), lambda n, k, x=value: n.__setitem__(k, x)))
        assert text.startswith(f"speed_ratio.value = {value!r}: must be -10..-0.1 or 0.1..10 (1)")


# ----------------------------------------------------------- physical relations

def test_polar_inertia_above_twice_the_diametral_one_is_no_rigid_body():
    # Perpendicular-axis theorem: J_polar <= J_y + J_z = 2 Jd; D4 has Jd = 0.03 kg*m^2.
    text = rejected(changed(("discs", "D4", "polar_inertia", "value"),
                            lambda n, k: n.__setitem__(k, 0.061)))
    assert text.startswith("discs.D4.polar_inertia.value = 0.061: must be <= 2 x "
                           "diametral_inertia (0.06 kg*m^2)")
    rotor_config_from_dict(changed(("discs", "D4", "polar_inertia", "value"),
                                   lambda n, k: n.__setitem__(k, 0.06)))   # a thin disc


def test_inertia_typed_in_kg_mm2_is_caught_by_the_radius_of_gyration():
    # 0.15 kg*m^2 written as 1.5e5 "kg*m^2" (i.e. kg*mm^2) on the 12 kg fan:
    # sqrt(1.5e5 / 12) = 112 m, no fan is that large.
    text = rejected(changed(("discs", "D1", "diametral_inertia", "value"),
                            lambda n, k: n.__setitem__(k, 9.9e4)))
    assert "discs.D1.diametral_inertia.value = 99000.0" in text
    assert f"radius of gyration sqrt(J/m) is {math.sqrt(9.9e4 / 12):.3g} m" in text
    assert text.endswith("it must be 0.001..3 m")


def test_unbalance_beyond_a_blade_off_eccentricity_is_refused():
    # 0.2 kg*m on the 10 kg LPT disc: e = U/m = 20 mm > 10 mm.
    text = rejected(changed(("unbalance", 0, "amount", "value"),
                            lambda n, k: n.__setitem__(k, 0.2)))
    assert text.startswith("unbalance[0].amount.value = 0.2: is an eccentricity U/m = 0.02 m "
                           "of the 10 kg disc D2; must be <= 0.01 m, i.e. amount <= 0.1 kg*m")


# ----------------------------------------------------------- files that are not configs

DEFAULT_TEXT = DEFAULT_ROTOR_CONFIG.read_text()


def alias_values() -> int:
    """Values of billion_laughs() expanded: level a holds 9 scalars, each next level 9
    of the previous; the meaning list holds levels a..i, discs level i again."""
    levels = [10]
    for _ in range(8):
        levels.append(1 + 9 * levels[-1])
    return 5 + sum(levels) + levels[-1]     # root, speed_ratio, value, unit, meaning list


def billion_laughs() -> str:
    """Nine levels of nine aliases: 1 KiB of YAML, ~1e9 values when expanded."""
    anchors = ", ".join(f"&{chr(98 + i)} [{', '.join([f'*{chr(97 + i)}'] * 9)}]"
                        for i in range(8))
    head = ('speed_ratio: {value: 1.5, unit: "1", meaning: [&a [x, x, x, x, x, x, x, x, x], '
            f"{anchors}]}}\n")
    return head + "discs: *i\n"


FILES = {
    "binary": (bytes(range(256)) * 40, "binary data (a NUL byte at offset 0)"),
    "empty": (b"", "empty; expected the sections speed_ratio, discs"),
    "blank": (b"\n  \n\t\n", "empty"),
    "comments only": (b"# a rotor\n# (to do)\n", "no YAML content (only comments"),
    "huge": (DEFAULT_TEXT.encode() + b"#" * (5 << 20) + b"\n", "larger than 1024 KiB"),
    "latin-1": (DEFAULT_TEXT.replace("Plausibility", "Plausibilit\u00e4t").encode(
        "latin-1", errors="replace"), "not UTF-8 text (byte 0xe4 at offset"),
    "a list": (b"- speed_ratio\n- discs\n", "must be a mapping of the sections"),
    "a scalar": (b"42\n", "(the file holds a YAML scalar)"),
    "malformed": (b"speed_ratio: {value: 1.5\ndiscs: [\n", "malformed YAML at line"),
    "deep": (b"[" * 100_000, "nested too deeply"),
    "long integer": (b'speed_ratio: {value: 1' + b"0" * 5000 + b', unit: "1"}\n',
                     "unreadable value"),
    "aliases": (billion_laughs().encode(),
                f"expands to {alias_values():.3g} values through YAML aliases; at most 100000"),
}


@pytest.mark.parametrize("name", FILES)
def test_files_that_are_not_rotor_configs(tmp_path, name):
    content, expected = FILES[name]
    path = tmp_path / "rotor.yaml"
    path.write_bytes(content)
    with pytest.raises(ConfigError) as err:
        load_rotor_config(path)
    text = str(err.value)
    assert expected in text and str(path) in text and "\n" not in text and len(text) < 500


def test_a_directory_and_a_missing_file(tmp_path):
    with pytest.raises(ConfigError, match="not a regular file"):
        load_rotor_config(tmp_path)
    with pytest.raises(ConfigError, match=r"cannot be read \(No such file or directory\)"):
        load_rotor_config(tmp_path / "missing.yaml")


def test_an_integer_beyond_float_range_is_out_of_range(tmp_path):
    path = tmp_path / "rotor.yaml"
    path.write_text(DEFAULT_TEXT.replace("value: 12.0, unit: kg", "value: 1" + "0" * 400
                                         + ", unit: kg"))
    with pytest.raises(ConfigError, match=r"discs\.D1\.mass\.value = inf: must be a finite "
                                          r"number >= 0\.001 and <= 10000 \(kg\)"):
        load_rotor_config(path)
