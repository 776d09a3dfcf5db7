"""The general rotor description: any topology, validated to the config's standard.

Every refusal names the key, the value and what is allowed; the paper's rotor in
config/rotors/paper.yaml is the default's twin; parts are found by name.
"""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

from rig_nodes.errors import ConfigError, RigError
from rig_nodes.model.config import load_rotor_config, rotor_config_from_dict
from rig_nodes.model.lumped import build_lumped
from rig_nodes.model.registry import build_model
from rig_nodes.paths import CONFIG_DIR, DEFAULT_ROTOR_CONFIG
from rig_nodes.validation import load_yaml

ROTORS = CONFIG_DIR / "rotors"
RAW = load_yaml(DEFAULT_ROTOR_CONFIG)


def edited(edit) -> dict:
    data = copy.deepcopy(RAW)
    edit(data)
    return data


def refused(data) -> str:
    with pytest.raises(ConfigError) as err:
        rotor_config_from_dict(data)
    text = str(err.value)
    assert "\n" not in text and len(text) < 500
    return text


def test_the_papers_example_file_is_the_default_rotor():
    for model in ("lumped", "fe"):
        a = build_model(model, load_rotor_config())
        b = build_model(model, load_rotor_config(ROTORS / "paper.yaml"))
        for name in ("M", "K", "C"):
            assert np.array_equal(getattr(a, name), getattr(b, name))
        for rotor in ("LP", "HP"):
            assert np.array_equal(a.G[rotor], b.G[rotor])


def test_a_rotor_that_is_a_mechanism_is_refused_naming_the_free_body():
    # Without the HP shaft, D3 sits on B3 alone (a point support): it can tilt freely.
    text = refused(edited(lambda d: d["connectors"].pop("hp_shaft")))
    assert text.startswith("discs.D3 = 'free to tilt': the rotor is a mechanism: D3 can tilt")
    # Without B1 and the coupling the fan has nothing at all.
    def loose_fan(d):
        d["supports"].pop("B1")
        d["connectors"].pop("coupling")
        d["fe"]["lp_sections"][0]["x_start"]["value"] = 0.10
    text = refused(edited(loose_fan))
    assert text.startswith("discs.D1 = 'free to translate': the rotor is a mechanism")


def test_legacy_sections_of_the_fixed_layout_say_where_they_go():
    text = refused(edited(lambda d: d.__setitem__("coupling", {})))
    assert text.startswith("coupling = \"a section of the paper's fixed layout\": the "
                           "description is general now: write it as connectors.coupling")


@pytest.mark.parametrize("edit,expected", [
    (lambda d: d["discs"].__setitem__("B1", copy.deepcopy(d["discs"]["D1"])),
     "supports.B1 = 'B1': is already the name of discs.B1"),
    (lambda d: d["discs"].__setitem__("D 5", copy.deepcopy(d["discs"]["D1"])),
     "discs: name = 'D 5': must be 1..40 ASCII letters, digits and _"),
    (lambda d: [d["discs"][n].__setitem__("rotor", "LP") for n in ("D3", "D4")],
     "a dual rotor needs at least one disc with rotor: HP"),
    (lambda d: d["supports"].clear(), "supports = {}: must be a mapping of 1..128 named parts"),
    (lambda d: d["inter_shaft_bearing"]["B4"].__setitem__("lp_disc", "D3"),
     ("inter_shaft_bearing.B4.lp_disc = 'D3': must be a disc of the LP rotor (D1, D2); D3 is "
      "on the HP rotor")),
    (lambda d: d["flexible_shafts"]["lpt_shaft"].__setitem__("end_support", "B2"),
     "flexible_shafts.lpt_shaft.end_support = 'B2': must differ from start_support"),
    (lambda d: d["connectors"]["hp_shaft"]["end1"].__setitem__("disc", "D4"),
     "connectors.hp_shaft.end2.x = 0.8: must be greater than end1's x (0.8 m)"),
    (lambda d: d["connectors"]["hp_shaft"]["end1"].__setitem__("side", "front"),
     "connectors.hp_shaft.end1.side: unknown key; allowed keys here: disc, x"),
    (lambda d: d.__setitem__("hp_speed_table", {"lp_rpm": [0, 1000], "hp_rpm": [0, 1500]}),
     "hp_speed_table = 'given with speed_ratio': give exactly one of"),
])
def test_topology_errors_name_key_value_and_what_is_allowed(edit, expected):
    assert expected in refused(edited(edit))


def table(lp, hp):
    def edit(d):
        d.pop("speed_ratio")
        d["hp_speed_table"] = {"lp_rpm": lp, "hp_rpm": hp}
    return edited(edit)


@pytest.mark.parametrize("lp,hp,expected", [
    ([0, 1000, 900], [0, 1, 2], ("hp_speed_table.lp_rpm[2] = 900: must be greater than "
                                 "lp_rpm[1] (1000): LP ascending")),
    ([0, 1000], [0, 1500, 3000], "hp_speed_table.hp_rpm = '3 values': must have as many"),
    ([0, 1000, 2000], [0, -1500, 10], ("hp_speed_table.hp_rpm = [0, -1500, 10]: must not "
                                       "change sign")),
    ([0, 1000], [0, float("nan")], "hp_speed_table.hp_rpm[1] = nan: must be a finite number"),
    ([0], [0], "hp_speed_table.lp_rpm = [0]: must be a list of 2..1000 speeds"),
    ([0, 1000], [0, 0], "hp_speed_table.hp_rpm[1] = 0: the table's top point must have"),
])
def test_bad_hp_speed_tables_are_refused(lp, hp, expected):
    assert expected in refused(table(lp, hp))


def test_an_hp_speed_table_is_the_law_of_every_analysis():
    # A counter-rotating HP whose ratio falls from -2 at idle to -1.5 at top speed.
    cfg = rotor_config_from_dict(table([0, 2000, 8000], [0, -4000, -12000]))
    system = build_lumped(cfg)
    rpm = 2 * np.pi / 60
    assert system.hp_speed(np.array([1000, 2000, 5000]) * rpm) / rpm == pytest.approx(
        [-2000, -4000, -8000])
    assert system.hp_speed(1000 * rpm, ratio=1.5) / rpm == pytest.approx(1500)
    assert cfg.speed_ratio == pytest.approx(-1.5)
    with pytest.raises(RigError, match="beyond the hp_speed_table"):
        system.hp_speed(9000 * rpm)


def test_parts_are_found_by_name_in_both_models():
    cfg = load_rotor_config()
    for model in ("lumped", "fe"):
        s = build_model(model, cfg)
        assert s.body_dofs("D2") == s.discs["D2"].dofs
        assert s.body_dofs("D2", "theta_z") == (s.discs["D2"].dofs[3],)
        # A support's point map is its attachment: B2 acts on the D2 body at its plane.
        row = s.point_map("B2")
        assert row.shape == (2, s.n_dof)
        k = s.element("B2").local_stiffness()
        assert np.allclose(row.T @ k @ row, s.element("B2").transform(s.n_dof).T @ k
                           @ s.element("B2").transform(s.n_dof))
        assert s.point_map("coupling" if model == "lumped" else "B4").shape[1] == s.n_dof
        with pytest.raises(KeyError, match="'D9': not a disc"):
            s.body_dofs("D9")


def test_an_inter_shaft_bearing_off_its_bodies_is_refused():
    text = refused(edited(lambda d: d["inter_shaft_bearing"]["B4"]["x"].__setitem__("value",
                                                                                      3.0)))
    assert text == ("inter_shaft_bearing.B4.x.value = 3.0: is 1.75 m outside the D2 body "
                    "(its other planes span 0.4..1.25 m); a bearing sits on the body it "
                    "carries, at most 0.5 m beyond its span")


def test_campbell_follows_an_hp_speed_table():
    from rig_nodes.model import RAD_S_PER_RPM, campbell
    lp_pts, hp_pts = [0, 2000, 8000], [0, -4000, -12000]
    system = build_lumped(rotor_config_from_dict(table(lp_pts, hp_pts)))
    result = campbell(system, np.linspace(0, 8000, 100) * RAD_S_PER_RPM, n_modes=6)
    assert result.hp_rpm == pytest.approx(np.interp(result.lp_rpm, lp_pts, hp_pts))
    hp = [c for c in result.critical_speeds if c.excitation == "HP"]
    assert hp
    for c in result.critical_speeds:
        assert c.hp_rpm == pytest.approx(np.interp(c.lp_rpm, lp_pts, hp_pts), rel=1e-9)
        line = c.lp_rpm if c.excitation == "LP" else abs(c.hp_rpm)
        assert c.frequency_hz == pytest.approx(line / 60, rel=1e-3)
    assert all(c.excitation_whirl == "backward" for c in hp)


def test_a_config_is_found_by_repository_path_or_name_from_any_folder(tmp_path, monkeypatch):
    from rig_nodes.model.config import rotor_config_path
    monkeypatch.chdir(tmp_path)
    want = ROTORS / "counter_rotating.yaml"
    for given in ("config/rotors/counter_rotating.yaml", "counter_rotating",
                  "counter_rotating.yaml"):
        assert rotor_config_path(given).resolve() == want.resolve()
    (tmp_path / "counter_rotating.yaml").write_text("a file here wins")
    assert rotor_config_path("counter_rotating.yaml") == Path("counter_rotating.yaml")
    with pytest.raises(ConfigError, match=r"'nowhere.yaml': cannot be read"):
        load_rotor_config("nowhere.yaml")
