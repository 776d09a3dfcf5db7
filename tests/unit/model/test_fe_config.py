"""The fe: section of config/rotor.yaml: bad input is rejected with field, value and range."""

import math

import pytest
from test_rotor_config import broken

from rig_nodes.errors import ConfigError
from rig_nodes.model.config import load_rotor_config, rotor_config_from_dict
from rig_nodes.model.fe import build_fe
from rig_nodes.paths import DEFAULT_ROTOR_CONFIG
from rig_nodes.validation import load_yaml


@pytest.fixture(scope="module")
def raw():
    return load_yaml(DEFAULT_ROTOR_CONFIG)


def test_default_section_is_parsed(raw):
    fe = load_rotor_config().extra["fe"]
    assert (fe.lp_nodes, fe.hp_nodes, fe.lpt_shaft, fe.shaft_mass) == (30, 12, "equivalent_bearings",
                                                                       "from_discs")
    coupling = fe.section("coupling")
    assert coupling.tube.material.name == "steel" and coupling.mass_from == ("D1", "D2")
    nu = 0.3
    assert coupling.tube.material.G == pytest.approx(coupling.tube.material.E / (2 * (1 + nu)))


LP = ("fe", "lp_sections")


@pytest.mark.parametrize("path,value,expected", [
    (("fe", "mesh", "lp_nodes", "value"), 2.5, "fe.mesh.lp_nodes.value = 2.5: must be an integer >= 2"),
    (("fe", "mesh", "hp_nodes", "unit"), "nodes", "fe.mesh.hp_nodes.unit = 'nodes': must be '1'"),
    (("fe", "reduction_modes", "value"), -1, "fe.reduction_modes.value = -1: must be an integer >= 0"),
    (("fe", "lpt_shaft"), "glued", "fe.lpt_shaft = 'glued': must be one of equivalent_bearings, series_shaft"),
    (("fe", "shaft_mass"), "none", "fe.shaft_mass = 'none': must be one of from_discs, added"),
    (("fe", "materials", "steel", "E", "value"), math.nan, "fe.materials.steel.E.value = nan: must be a finite number >= 1e+09 and <= 1e+13 (Pa)"),
    (("fe", "materials", "steel", "nu", "value"), 0.5, "fe.materials.steel.nu.value = 0.5: must be a finite number > -1 and < 0.5"),
    (("fe", "materials", "steel", "density", "unit"), "g/cm^3", "fe.materials.steel.density.unit = 'g/cm^3': must be 'kg/m^3'"),
    ((*LP, 1, "material"), "unobtainium", "fe.lp_sections[1].material = 'unobtainium': must be one of steel, rigid_link"),
    ((*LP, 1, "inner_diameter", "value"), 0.06, "fe.lp_sections[1].inner_diameter.value = 0.06: must be smaller than outer_diameter"),
    ((*LP, 1, "outer_diameter", "value"), 0.0, "fe.lp_sections[1].outer_diameter.value = 0.0: must be a finite number >= 0.001 and <= 3 (m)"),
    ((*LP, 1, "x_start", "value"), 0.21, "fe.lp_sections[1].x_start.value = 0.21: must equal the previous section's x_end (0.2 m)"),
    ((*LP, 0, "x_end", "value"), 0.04, "fe.lp_sections[0].x_end.value = 0.04: must be greater than x_start (0.05 m)"),
    ((*LP, 1, "mass_from"), ["D1", "D3"], "fe.lp_sections[1].mass_from[1] = 'D3': must be one of D1, D2"),
    ((*LP, 1, "name"), "fan_shaft", "section name = 'fan_shaft': section names must be unique"),
])
def test_bad_values_are_named(raw, path, value, expected):
    with pytest.raises(ConfigError) as err:
        rotor_config_from_dict(broken(raw, path, value))
    assert expected in str(err.value)


def test_unknown_and_missing_keys(raw):
    with pytest.raises(ConfigError, match=r"^fe\.mesh\.lp_node: unknown key"):
        rotor_config_from_dict(broken(raw, ("fe", "mesh", "lp_node"), 3))
    with pytest.raises(ConfigError, match=r"^fe\.lp_sections\[2\]\.inner_diameter: missing key"):
        rotor_config_from_dict(broken(raw, (*LP, 2, "inner_diameter"), delete=True))


def test_geometry_against_the_rest_of_the_file_is_checked_by_the_builder(raw):
    # The LP sections must reach the B5 plane (1.25 m).
    short = rotor_config_from_dict(broken(raw, (*LP, 2, "x_end", "value"), 1.2))
    with pytest.raises(ConfigError, match=r"fe\.lp_sections = '0\.05\.\.1\.2 m': the sections must "
                                          r"cover every plane of the LP rotor; B5 is at 1\.25 m"):
        build_fe(short)
    few = rotor_config_from_dict(broken(raw, ("fe", "mesh", "hp_nodes", "value"), 3))
    with pytest.raises(ConfigError, match=r"fe\.mesh\.hp_nodes\.value = 3: must be at least 4"):
        build_fe(few)
    heavy = rotor_config_from_dict(broken(raw, ("fe", "hp_sections", 1, "inner_diameter", "value"),
                                          0.0))
    with pytest.raises(ConfigError, match=r"shaft sections whose mass_from names D4 weigh more"):
        build_fe(heavy)


def test_a_config_without_the_section_cannot_build_the_fe_model(raw):
    cfg = rotor_config_from_dict(broken(raw, ("fe",), delete=True))
    assert "fe" not in cfg.extra
    with pytest.raises(ConfigError, match=r"fe: missing section"):
        build_fe(cfg)
