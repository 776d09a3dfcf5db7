"""The `fe:` section of config/rotor.yaml: shaft geometry and mesh of the FE model.

Only what the beam model adds to the lumped config lives here (materials,
tube sections along each rotor, mesh density, reduction); discs, supports,
the inter-shaft bearing, probes and unbalance are shared with the lumped model.
The section is registered in `config.EXTRA_SECTIONS`, so `load_rotor_config`
validates it and puts an `FEConfig` into ``cfg.extra["fe"]``. Checks that need
the rest of the file (sections covering every plane of their rotor) are made
by the builder, `rig_nodes.model.fe`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from rig_nodes import validation as v
from rig_nodes.model.config import POSITION, _param, _params
from rig_nodes.model.fe_beam import Material, TubeSection

LPT_MAPPINGS = ("equivalent_bearings", "series_shaft")
SHAFT_MASS = ("from_discs", "added")
# Plausible ranges (SI). E: polymers (1e9) .. diamond (1.2e12) and the near-rigid hubs'
# 10 x steel (2.06e12). Density: the hubs' 1/1000 of steel (7.85) .. osmium (22600).
# nu: the thermodynamic bounds of an isotropic solid, -1 < nu < 0.5 (open: checked below).
MODULUS = (1e9, 1e13)
DENSITY = (1.0, 3e4)
DIAMETER = (1e-3, 3.0)                 # m: a 1 mm wire .. the largest engine drums
FIT_RATIO = (1e-3, 1e3)                # recorded stiffness ratios: positive, near 1
MATERIAL_PARAMS = (("E", "Pa", MODULUS), ("nu", "1", (-1.0, 0.5)), ("density", "kg/m^3", DENSITY))
SECTION_PARAMS = (("x_start", "m", POSITION), ("x_end", "m", POSITION),
                  ("outer_diameter", "m", DIAMETER), ("inner_diameter", "m", (0.0, DIAMETER[1])))
SECTION_KEYS = ("name", "material", "mass_from") + tuple(k for k, _, _ in SECTION_PARAMS)
ROTOR_SECTIONS = {"LP": "lp_sections", "HP": "hp_sections"}
# The paper's discs per rotor: what mass_from may name when no description is given.
PAPER_DISCS = {"LP": ("D1", "D2"), "HP": ("D3", "D4")}
MIN_NODES = 2
# Assembly is dense (n_dof^2 per element) and the full model's eigenproblem grows
# with n_dof^3: 200 nodes per rotor (1600 DOF, ~10 s to build) is far past the
# mesh convergence (doubling the paper's 30 + 12 moves the first modes < 0.5 %).
MAX_NODES = 200


@dataclass(frozen=True)
class SectionSpec:
    """A uniform tube from x_start to x_end (m) along one rotor."""
    name: str
    x_start: float
    x_end: float
    tube: TubeSection
    # Discs whose lumped mass includes this section's (shared equally); with
    # ``shaft_mass: from_discs`` the FE takes it out of them again.
    mass_from: tuple[str, ...] = ()

    @property
    def length(self) -> float:
        return self.x_end - self.x_start


@dataclass(frozen=True)
class FEConfig:
    lp_nodes: int
    hp_nodes: int
    reduction_modes: int                       # per plane; 0 = no reduction
    lpt_shaft: str                             # one of LPT_MAPPINGS
    shaft_mass: str                            # one of SHAFT_MASS
    materials: dict[str, Material]
    sections: dict[str, tuple[SectionSpec, ...]]   # "LP"/"HP" -> front to rear
    # Switches for comparisons (not in the file): Euler-Bernoulli shafts.
    shear: bool = True
    rotary_inertia: bool = True
    fit: dict = field(default_factory=dict, compare=False)   # recorded fit result

    def nodes(self, rotor: str) -> int:
        return self.lp_nodes if rotor == "LP" else self.hp_nodes

    def section(self, name: str) -> SectionSpec:
        for secs in self.sections.values():
            for s in secs:
                if s.name == name:
                    return s
        raise KeyError(name)


def parse_fe_section(raw, where: str = "fe",
                     discs: dict[str, tuple[str, ...]] | None = None) -> FEConfig:
    """Validate the `fe:` mapping; errors name the dotted field, value and range.
    `discs`: the description's disc names per rotor (what ``mass_from`` may name)."""
    rotor_discs: dict[str, tuple[str, ...]] = dict(PAPER_DISCS if discs is None else discs)
    v.check_keys(where, raw, ("mesh", "reduction_modes", "lpt_shaft", "shaft_mass", "materials",
                              "lp_sections", "hp_sections"), ("fit",))
    mesh = v.check_keys(f"{where}.mesh", raw["mesh"], ("lp_nodes", "hp_nodes"))
    counts = {key: _count(f"{where}.mesh.{key}", mesh[key], MIN_NODES, MAX_NODES)
              for key in ("lp_nodes", "hp_nodes")}
    reduction = _count(f"{where}.reduction_modes", raw["reduction_modes"], 0, 1000)
    mapping = v.choice(f"{where}.lpt_shaft", raw["lpt_shaft"], LPT_MAPPINGS)
    shaft_mass = v.choice(f"{where}.shaft_mass", raw["shaft_mass"], SHAFT_MASS)

    mats_raw = raw["materials"]
    if not isinstance(mats_raw, dict) or not mats_raw:
        raise v.fail(f"{where}.materials", mats_raw, "must be a mapping of named materials")
    materials = {name: _material(f"{where}.materials.{name}", name, m)
                 for name, m in mats_raw.items()}

    sections = {rotor: _sections(f"{where}.{key}", raw[key], materials, rotor_discs[rotor])
                for rotor, key in ROTOR_SECTIONS.items()}
    names = [s.name for secs in sections.values() for s in secs]
    for n in names:
        if names.count(n) > 1:
            raise v.fail(f"{where}: section name", n, "section names must be unique")
    fit = raw.get("fit", {})
    if not isinstance(fit, dict):
        raise v.fail(f"{where}.fit", fit, "must be a mapping (the recorded fit result)")
    if fit:
        v.check_keys(f"{where}.fit", fit, ("stiffness_ratio_min", "stiffness_ratio_max"))
    fit = {k: _param(f"{where}.fit.{k}", val, "1", FIT_RATIO) for k, val in fit.items()}
    return FEConfig(lp_nodes=counts["lp_nodes"], hp_nodes=counts["hp_nodes"],
                    reduction_modes=reduction, lpt_shaft=mapping, shaft_mass=shaft_mass,
                    materials=materials,
                    sections=sections, fit=fit)


def _count(where: str, raw, low: int, high: int) -> int:
    """An integer {value, unit: "1"} parameter; the message shows the value as written."""
    return int(_param(where, raw, "1", (low, high), integer=True))


def _material(where: str, name: str, raw) -> Material:
    p = _params(where, raw, MATERIAL_PARAMS)
    nu = v.number(f"{where}.nu.value", p["nu"], low=-1.0, high=0.5, low_open=True,
                  high_open=True)
    return Material(name=name, E=p["E"], G=p["E"] / (2 * (1 + nu)), density=p["density"])


def _sections(where: str, raw, materials: dict[str, Material],
              disc_names: tuple[str, ...]) -> tuple[SectionSpec, ...]:
    if not isinstance(raw, list) or not raw:
        raise v.fail(where, raw, "must be a list of sections from front to rear")
    out: list[SectionSpec] = []
    for i, s in enumerate(raw):
        w = f"{where}[{i}]"
        v.check_keys(w, s, SECTION_KEYS)
        name = v.string(f"{w}.name", s["name"])
        mat = v.choice(f"{w}.material", s["material"], materials)
        mass_from = s["mass_from"]
        if not isinstance(mass_from, list) or not mass_from:
            raise v.fail(f"{w}.mass_from", mass_from, "must be a list of one or more disc names "
                         "(the discs whose lumped mass includes this section)")
        for j, dname in enumerate(mass_from):
            v.choice(f"{w}.mass_from[{j}]", dname, disc_names)
        p = _params(w, {k: s[k] for k, _, _ in SECTION_PARAMS}, SECTION_PARAMS)
        if not p["x_end"] > p["x_start"]:
            raise v.fail(f"{w}.x_end.value", p["x_end"],
                         f"must be greater than x_start ({p['x_start']:g} m)")
        if not p["inner_diameter"] < p["outer_diameter"]:
            raise v.fail(f"{w}.inner_diameter.value", p["inner_diameter"],
                         f"must be smaller than outer_diameter ({p['outer_diameter']:g} m)")
        if out and abs(p["x_start"] - out[-1].x_end) > 1e-12:
            raise v.fail(f"{w}.x_start.value", p["x_start"],
                         f"must equal the previous section's x_end ({out[-1].x_end:g} m): "
                         f"sections are contiguous")
        out.append(SectionSpec(name, p["x_start"], p["x_end"],
                               TubeSection(p["outer_diameter"], p["inner_diameter"],
                                           materials[mat]), tuple(mass_from)))
    return tuple(out)
