"""Campaign files: designs expand to the right cases, seeds are reproducible, bad input is one
line naming the field, the value and what is allowed."""

import math

import numpy as np
import pytest

from rig_nodes.campaign import params as P
from rig_nodes.campaign.spec import (
    MAX_CASES,
    campaign_from_dict,
    case_seed,
    load_campaign,
)
from rig_nodes.errors import RigError
from rig_nodes.model.config import load_rotor_config

B4 = ["inter_shaft_bearing.B4.ky", "inter_shaft_bearing.B4.kz"]


def model(design, **top):
    return campaign_from_dict({"name": "t", "kind": "model", "base": {}, "design": design, **top})


def error(design=None, **top):
    data = {"name": "t", "kind": "model", "base": {}, "design": design or {"cases": [{}]}}
    data.update(top)
    with pytest.raises(RigError) as info:
        campaign_from_dict(data)
    text = str(info.value)
    assert "\n" not in text and "Traceback" not in text
    return text


def test_shipped_b4_sensitivity_is_a_log_grid_over_both_b4_stiffnesses():
    c = load_campaign("b4_sensitivity")
    assert c.kind == "model" and c.design == "grid" and len(c.cases) == 21
    (p,) = c.parameters
    assert p.paths == tuple(B4) and p.unit == "N/m" and p.scale == "log"
    values = [case.values[p.name] for case in c.cases]
    assert values[0] == pytest.approx(1e6) and values[-1] == pytest.approx(1e8)
    ratios = np.diff(np.log10(values))               # equal steps of a decade / 10
    assert np.allclose(ratios, 0.1)
    # each case sets ky and kz together
    keys = c.case_values(c.cases[3])
    assert set(keys) == {("inter_shaft_bearing", "B4", "ky"), ("inter_shaft_bearing", "B4", "kz")}
    assert len(set(keys.values())) == 1


def test_grid_is_the_cartesian_product_and_each_case_sets_its_values():
    c = model({"grid": [{"path": "supports.B3.ky", "values": [1e6, 2e6, 3e6]},
                        {"name": "ratio", "path": "speed_ratio",
                         "linear": {"from": 1.2, "to": 1.6, "points": 5}}]})
    assert len(c.cases) == 15
    pairs = {(case.values["supports.B3.ky"], round(case.values["ratio"], 9)) for case in c.cases}
    assert len(pairs) == 15
    raw = P.with_values(c.base.rotor_raw, c.case_values(c.cases[14]))
    cfg = P.rotor_config(raw, "case 14")
    assert cfg.supports["B3"].ky == 3e6 and cfg.speed_ratio == pytest.approx(1.6)
    assert cfg.supports["B3"].kz == load_rotor_config().supports["B3"].kz   # untouched
    # the base mapping itself is not changed by a case
    assert c.base.rotor_raw["speed_ratio"]["value"] == 1.5
    assert c.base.rotor_raw["supports"]["B3"]["ky"]["value"] == 1.39208e6


def test_random_draws_follow_their_distributions_and_their_seeds():
    design = {"random": {"cases": 1000, "parameters": [
        {"name": "u", "path": "unbalance[0].amount", "normal": {"mean": 1e-4, "std": 1e-5}},
        {"name": "k", "path": "supports.B3.ky", "lognormal": {"median": 1.4e6, "sigma": 0.2},
         "seed": 5},
        {"name": "r", "path": "speed_ratio", "uniform": {"low": 1.3, "high": 1.7}}]}}
    a, b = model(design, seed=1), model(design, seed=1)
    u = np.array([c.values["u"] for c in a.cases])
    k = np.array([c.values["k"] for c in a.cases])
    r = np.array([c.values["r"] for c in a.cases])
    # sample statistics within 4 standard errors of the distributions' own
    n = len(u)
    assert abs(u.mean() - 1e-4) < 4 * 1e-5 / math.sqrt(n)
    assert abs(np.log(k).mean() - math.log(1.4e6)) < 4 * 0.2 / math.sqrt(n)
    assert abs(np.log(k).std() - 0.2) < 4 * 0.2 / math.sqrt(2 * n)
    assert r.min() >= 1.3 and r.max() < 1.7 and abs(r.mean() - 1.5) < 4 * 0.4 / math.sqrt(12 * n)
    # same file, same draws; another campaign seed changes the unseeded ones only
    assert [c.values for c in a.cases] == [c.values for c in b.cases]
    other = model(design, seed=2)
    assert [c.values["k"] for c in other.cases] == list(k)
    assert [c.values["u"] for c in other.cases] != list(u)


def test_latin_hypercube_puts_one_sample_in_each_stratum_of_each_parameter():
    n = 50
    c = model({"latin_hypercube": {"cases": n, "seed": 3, "parameters": [
        {"path": "supports.B3.ky", "low": 1e6, "high": 1e8, "scale": "log"},
        {"path": "speed_ratio", "low": 1.2, "high": 1.8}]}})
    ky = np.array([case.values["supports.B3.ky"] for case in c.cases])
    ratio = np.array([case.values["speed_ratio"] for case in c.cases])
    strata_ky = np.floor((np.log10(ky) - 6) / 2 * n).astype(int)
    strata_r = np.floor((ratio - 1.2) / 0.6 * n).astype(int)
    assert sorted(strata_ky) == list(range(n)) and sorted(strata_r) == list(range(n))


def test_case_seeds_depend_on_campaign_seed_and_index_only():
    seeds = [case_seed(7, i) for i in range(100)]
    assert len(set(seeds)) == 100
    assert seeds == [case_seed(7, i) for i in range(100)]
    assert seeds != [case_seed(8, i) for i in range(100)]
    c = model({"cases": [{"name": "a"}, {"name": "b"}]}, seed=7)
    assert [x.seed for x in c.cases] == seeds[:2]


def test_explicit_cases_with_labels():
    c = model({"cases": [{"name": "soft", "set": {"supports.B3.ky": 1e6},
                          "labels": {"group": "soft"}},
                         {"name": "default", "labels": {"group": "reference"}}]})
    assert [x.name for x in c.cases] == ["soft", "default"]
    assert c.cases[0].values == {"supports.B3.ky": 1e6} and c.cases[1].values == {}
    assert c.cases[1].labels == {"group": "reference"}


@pytest.mark.parametrize("design, top, words", [
    ({"grid": [{"path": "inter_shaft_bearing.B4.kyy", "values": [1e6]}]}, {},
     ["design.grid[0].path", "kyy", "allowed there: lp_disc, hp_disc, x, ky, kz, k_theta, cy, cz"]),
    ({"grid": [{"path": "inter_shaft_bearing.B4", "values": [1e6]}]}, {},
     ["design.grid[0].path", "not a {value, unit} parameter"]),
    ({"grid": [{"path": "unbalance[5].amount", "values": [1e-4]}]}, {},
     ["unbalance[5].amount", "2 entries"]),
    ({"grid": [{"path": "supports.B3.ky", "log": {"from": 0, "to": 1e7, "points": 5}}]}, {},
     ["design.grid[0].log.from", "> 0"]),
    ({"grid": [{"path": "supports.B3.ky", "log": {"from": 1e7, "to": 1e6, "points": 5}}]}, {},
     ["design.grid[0].log.to", "greater than from"]),
    ({"grid": [{"path": "supports.B3.ky", "values": [1e6], "step": 3}]}, {},
     ["design.grid[0].step", "unknown key"]),
    ({"grid": [{"path": "supports.B3.ky", "values": [1e12]}]}, {},
     ["case 0", "supports.B3.ky.value", "1e+12", "<= 1e+10"]),
    ({"grid": [{"path": "supports.B3.ky", "linear": {"from": 1e6, "to": 2e6, "points": 1000}},
               {"path": "supports.B3.kz", "linear": {"from": 1e6, "to": 2e6, "points": 1000}}]},
     {}, ["design.grid", "1000000 cases", f"limit {MAX_CASES}"]),
    ({"grid": [{"path": "supports.B3.ky", "values": [1e6, 2e6, 3e6]}]}, {"max_cases": 2},
     ["design.grid", "3 cases", "max_cases = 2"]),
    ({"random": {"cases": 3, "parameters": [{"path": "speed_ratio",
                                             "normal": {"mean": 1.5, "std": 0}}]}}, {},
     ["design.random.parameters[0].normal.std", "> 0"]),
    ({"random": {"cases": 3, "parameters": [{"path": "speed_ratio",
                                             "gamma": {"k": 1}}]}}, {},
     ["gamma", "unknown key", "normal, uniform, lognormal"]),
    ({"random": {"cases": 3, "parameters": [{"path": "unbalance[0].amount",
                                             "normal": {"mean": 1e-4, "std": 1e-3}}]}}, {},
     ["case", "unbalance[0].amount.value", ">= 0"]),
    ({"shuffle": {}}, {}, ["design", "grid, random, latin_hypercube, cases"]),
    ({"cases": [{"name": "a", "schedule": "runup"}]}, {},
     ["design.cases[0].schedule", "not used by model cases"]),
    ({"cases": [{"name": "a"}, {"name": "a"}]}, {}, ["design.cases[1].name", "each case name once"]),
    (None, {"kind": "simulation"}, ["kind", "'simulation'", "model, run"]),
    (None, {"seed": -1}, ["seed", "-1", ">= 0"]),
    (None, {"colour": "red"}, ["colour", "unknown key"]),
    (None, {"base": {"schedule": "runup"}}, ["base.schedule", "not used by model cases"]),
    (None, {"base": {"model": "beam"}}, ["base.model", "'beam'", "lumped, fe"]),
    (None, {"base": {"sweep": {"speeds": 1e6}}}, ["base.sweep.speeds", "<= 2000"]),
    (None, {"base": {"rotor": "nowhere.yaml"}}, ["base.rotor", "nowhere.yaml"]),
])
def test_bad_campaigns_are_one_line_naming_field_value_and_allowed(design, top, words):
    text = error(design, **top)
    for w in words:
        assert w in text, text


def test_run_campaign_checks_its_schedule_and_duration():
    base = {"name": "t", "kind": "run", "design": {"cases": [{}]}}
    with pytest.raises(RigError, match="base.schedule.*no_such"):
        campaign_from_dict({**base, "base": {"schedule": "no_such"}})
    with pytest.raises(RigError, match=r"base.duration_s = -1.*> 0"):
        campaign_from_dict({**base, "base": {"duration_s": -1}})
    with pytest.raises(RigError, match="base.sweep: not used by run cases"):
        campaign_from_dict({**base, "base": {"sweep": {}}})
    with pytest.raises(RigError, match=r"base.orders\[0\]"):
        campaign_from_dict({**base, "base": {"orders": ["7xQQ"]}})


def test_a_file_that_is_no_campaign(tmp_path):
    bad = tmp_path / "c.yaml"
    bad.write_text("name: t\nkind: model\nbase: {}\ndesign: {grid: [{path: speed_ratio, "
                   "values: [1.5, .nan]}]}\n")
    with pytest.raises(RigError) as info:
        load_campaign(str(bad))
    assert str(bad) in str(info.value) and "values[1]" in str(info.value)
    binary = tmp_path / "b.yaml"
    binary.write_bytes(b"\x00\x01" * 100)
    with pytest.raises(RigError):
        load_campaign(str(binary))
    with pytest.raises(RigError, match="shipped: .*b4_sensitivity"):
        load_campaign("no_such_campaign")


def test_shipped_fault_dataset_labels_every_fault_kind_at_three_severities_and_speeds():
    from rig_nodes.faults.registry import KINDS
    c = load_campaign("fault_dataset")
    assert c.kind == "run"
    kinds = {}
    for case in c.cases:
        for f in case.faults or ():
            kinds.setdefault(f["kind"], set()).add((case.labels["severity"],
                                                    case.labels["speed_rpm"]))
    assert set(kinds) == set(KINDS)          # a new fault kind needs its rows here too
    assert all(len(pairs) == 9 for pairs in kinds.values())
    healthy = [case for case in c.cases if not case.faults]
    assert {case.labels["speed_rpm"] for case in healthy} == {"2500", "3500", "5000"}


def test_shipped_monte_carlo_draws_stay_in_the_config_ranges():
    c = load_campaign("unbalance_monte_carlo")
    assert c.kind == "run" and c.design == "random" and len(c.cases) == 24
    amounts = [case.values["LPT unbalance"] for case in c.cases]
    assert min(amounts) > 0 and len(set(amounts)) == 24
