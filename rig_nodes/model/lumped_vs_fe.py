"""Analytical (lumped, paper Section 2) vs FE (Section 4.2) natural frequencies and modes.

Three cases, as the paper's Figs. 7-9: the LP rotor alone, the HP rotor alone
and the coupled system. "Alone" = the other rotor held fixed, i.e. removed
with the inter-shaft bearing B4 grounded on the kept side
(`subsystems.rotor_alone`), the same cut for both models.

Modes are the undamped standstill modes of the y bending plane (with
isotropic supports the z-plane ones are the same, and at standstill the two
planes decouple), solved as a real symmetric problem, so pairs are exact and
mode shapes are unique. Mode i of one model is compared with mode i of the
other (the paper's order); the MAC uses the disc DOFs only
(`modal.mac`), the characters come from `characters.py`.

Where a mode misses the acceptance (5 % on frequency, MAC >= 0.9, same
character) the report says why, from numbers computed here:

- the FE's static stiffness at the discs along the analytical mode shape,
  relative to the lumped K (Guyan; 1 = same statics), and the section that
  stores most of the strain energy in that shape;
- FE variants that each undo one difference to the rigid-flexible model:
  massless shafts (Guyan to the disc DOFs, the lumped model's Eq. 1),
  Euler-Bernoulli shafts (no shear, no rotary inertia), the shafts' mass added
  on top of the discs, and the LPT shaft in series with the bearings.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from rig_nodes.model.characters import energy_shares, mode_character
from rig_nodes.model.config import RotorConfig
from rig_nodes.model.fe import build_fe, equivalent_bearings, fe_config_of
from rig_nodes.model.fe_beam import ShaftElement, TubeSection, shear_parameter
from rig_nodes.model.fe_fit import static_mismatch
from rig_nodes.model.lumped import build_lumped
from rig_nodes.model.modal import ModalResult, mac, make_mode
from rig_nodes.model.reduction import planar_modes
from rig_nodes.model.subsystems import massless_shafts, rotor_alone, rotor_dofs, static_transform
from rig_nodes.model.system import RotorSystem

ACCEPT_REL = 0.05
GOAL_REL = 0.03
ACCEPT_MAC = 0.90
N_COMPARED = 3
CASES = {"coupled": ("Coupled dual-rotor system", "Fig. 9", None),
         "lp_alone": ("LP rotor alone (HP fixed, B4 grounded)", "Fig. 7", "LP"),
         "hp_alone": ("HP rotor alone (LP fixed, B4 grounded)", "Fig. 8", "HP")}


# ------------------------------------------------------------------ modes

def _forward_circular(v: np.ndarray) -> np.ndarray:
    """A y-plane shape (y, θz) as the forward circular mode: z = −i y, θy = i θz."""
    out = v.astype(complex)
    out[1::4] = -1j * v[0::4]
    out[2::4] = 1j * v[3::4]
    return out


def _with_all_discs(shape: np.ndarray, system: RotorSystem, reference: dict):
    """Shape and discs padded with motionless discs that `system` lacks (a rotor alone),
    so the four-disc character vocabulary applies."""
    n = len(shape)
    zero = tuple(range(n, n + 4))
    discs = {k: system.discs[k] if k in system.discs else replace(reference[k], dofs=zero)
             for k in reference}
    return np.concatenate([shape, np.zeros(4)]), discs


def standstill_modes(system: RotorSystem, n_modes: int, reference_discs: dict) -> ModalResult:
    """First undamped standstill modes (y plane) as a ModalResult (forward circular shapes)."""
    omega, shapes = planar_modes(system, "y", n_modes)
    modes = []
    for i in range(len(omega)):
        mode = make_mode(system, i, 1j * omega[i], _forward_circular(shapes[:, i]))
        padded, discs = _with_all_discs(mode.shape, system, reference_discs)
        mode.character, mode.shares = mode_character(padded, discs), energy_shares(padded, discs)
        modes.append(mode)
    return ModalResult(system, 0.0, 0.0, modes)


def disc_shapes(result: ModalResult) -> np.ndarray:
    d = result.system.disc_dofs()
    return np.array([m.shape[d] for m in result.modes]).T


# ------------------------------------------------------------------ comparison

@dataclass
class ModePair:
    mode: int                  # 1-based
    analytical_hz: float
    fe_hz: float
    mac: float
    analytical_character: str
    fe_character: str
    best_fe_mode: int          # FE mode (1-based) with the highest MAC to this analytical mode
    why: str = ""

    @property
    def relative_error(self) -> float:
        return self.fe_hz / self.analytical_hz - 1

    @property
    def meets(self) -> bool:
        return (abs(self.relative_error) <= ACCEPT_REL and self.mac >= ACCEPT_MAC
                and self.analytical_character == self.fe_character)

    def to_dict(self) -> dict:
        return {"mode": self.mode, "analytical_hz": self.analytical_hz, "fe_hz": self.fe_hz,
                "relative_error": self.relative_error, "mac": self.mac,
                "analytical_character": self.analytical_character,
                "fe_character": self.fe_character, "best_fe_mode": self.best_fe_mode,
                "meets_acceptance": self.meets, "within_goal": abs(self.relative_error) <= GOAL_REL,
                "why": self.why}


@dataclass
class Variant:
    name: str
    description: str
    frequencies_hz: list[float]      # first modes, in order
    macs: list[float]


@dataclass
class CaseComparison:
    case: str
    title: str
    figure: str
    analytical: ModalResult
    fe: ModalResult
    pairs: list[ModePair]
    variants: list[Variant] = field(default_factory=list)

    @property
    def accepted(self) -> bool:
        return all(p.meets for p in self.pairs)


def compare_modes(analytical: ModalResult, fe: ModalResult, n: int = N_COMPARED) -> list[ModePair]:
    m = mac(disc_shapes(analytical), disc_shapes(fe))
    pairs = []
    for i in range(n):
        a, f = analytical.modes[i], fe.modes[i]
        pairs.append(ModePair(i + 1, a.frequency_hz, f.frequency_hz, float(m[i, i]),
                              a.character, f.character, int(np.argmax(m[i])) + 1))
    return pairs


def ordered_frequencies(analytical: ModalResult, other: ModalResult, n: int):
    """Frequencies of the first n modes of `other` and each one's MAC with the same-order
    analytical mode (order, not shape, pairs them: close modes may mix)."""
    m = mac(disc_shapes(analytical), disc_shapes(other))
    return ([other.modes[i].frequency_hz for i in range(n)], [float(m[i, i]) for i in range(n)])


# ------------------------------------------------------------------ diagnosis

def _fe_static(fe: RotorSystem, rotor: str | None) -> tuple[np.ndarray, list[int]]:
    """Guyan transformation of the FE to its disc DOFs (one rotor's, the other fixed)."""
    discs = [d for d in fe.discs.values() if rotor is None or d.rotor == rotor]
    masters = [i for d in discs for i in d.dofs]
    free = None if rotor is None else rotor_dofs(fe, rotor)
    return static_transform(fe.K, masters, free), masters


def stiffness_ratio_along(lumped: RotorSystem, fe: RotorSystem, shape: np.ndarray,
                          rotor: str | None = None) -> float:
    """(φᴴ K_FE,c φ)/(φᴴ K_L φ) for a lumped shape φ at the disc DOFs (1 = same statics);
    `lumped` is the case's system, `fe` the full FE model (`rotor`: that rotor alone)."""
    t, _ = _fe_static(fe, rotor)
    phi = shape[lumped.disc_dofs()]
    kc = t.T @ fe.K @ t
    kl = lumped.K[np.ix_(lumped.disc_dofs(), lumped.disc_dofs())]
    return float(np.real(phi.conj() @ kc @ phi) / np.real(phi.conj() @ kl @ phi))


def strain_energy_by_section(lumped: RotorSystem, fe: RotorSystem, shape: np.ndarray,
                             rotor: str | None = None) -> dict[str, float]:
    """Share of the FE strain energy per shaft section and spring when the FE discs take
    the analytical mode shape and the rest of the FE is in static equilibrium."""
    t, _ = _fe_static(fe, rotor)
    q = t @ shape[lumped.disc_dofs()]
    shares: dict[str, float] = {}
    for el in fe.elements:
        k = el.local_stiffness()
        if k is None:
            continue
        u = el.transform(fe.n_dof) @ q
        key = el.name.split(".")[1] if isinstance(el, ShaftElement) else el.name
        shares[key] = shares.get(key, 0.0) + 0.5 * float(np.real(u.conj() @ k @ u))
    total = sum(shares.values())
    return {k: v / total for k, v in sorted(shares.items(), key=lambda kv: -kv[1])}


def _section_note(fe_cfg, name: str) -> str:
    try:
        s = fe_cfg.section(name)
    except KeyError:
        return f"the spring {name}"
    tube: TubeSection = s.tube
    phi = shear_parameter(tube, s.length)
    return (f"the {name} section (Ø{tube.outer_diameter * 1e3:.1f}/{tube.inner_diameter * 1e3:.1f} "
            f"mm, L/D = {s.length / tube.outer_diameter:.1f}, shear parameter Φ = {phi:.2f} "
            f"over its length)")


def explain(pair: ModePair, case: CaseComparison, lumped: RotorSystem, fe: RotorSystem,
            fe_cfg, rotor: str | None = None) -> str:
    """Why a mode misses the acceptance, from the static-stiffness ratio and the variants
    (`lumped`: the case's system; `fe`: the full FE model; `rotor`: the rotor alone)."""
    i = pair.mode - 1
    shape = case.analytical.modes[i].shape
    ratio = stiffness_ratio_along(lumped, fe, shape, rotor)
    energy = strain_energy_by_section(lumped, fe, shape, rotor)
    top = next(iter(energy))
    parts = [f"FE {pair.relative_error:+.1%}, MAC {pair.mac:.3f}"
             + ("" if pair.analytical_character == pair.fe_character else
                f", character '{pair.fe_character}' instead of '{pair.analytical_character}'")
             + "."]
    parts.append(f"Along the analytical shape the FE's static stiffness at the discs is "
                 f"{ratio:.3f} x the lumped K (frequency factor {math.sqrt(ratio) - 1:+.1%} "
                 f"from stiffness alone); {energy[top]:.0%} of its strain energy is in "
                 f"{_section_note(fe_cfg, top)}.")
    effects = {}
    for var in case.variants:
        f_v = var.frequencies_hz[i]
        err_v = f_v / pair.analytical_hz - 1
        effects[var.name] = pair.relative_error - err_v
        parts.append(f"{var.name}: {f_v:.1f} Hz ({err_v:+.1%}, MAC {var.macs[i]:.3f}).")
    # Contributions to the FE-analytical gap: the massless-shaft FE differs from the
    # lumped model by statics only; the default FE adds the shafts' mass to that; the
    # Euler-Bernoulli variant removes shear and rotary inertia.
    candidates = {"static stiffness of the FE shafts vs the lumped beams":
                  pair.relative_error - effects["massless shafts"]
                  if "massless shafts" in effects else math.sqrt(ratio) - 1}
    if "massless shafts" in effects:
        candidates["the shafts' distributed mass and inertia (the lumped model is massless "
                   "between the discs)"] = effects["massless shafts"]
    if "Euler-Bernoulli shafts" in effects:
        candidates["shear deformation and rotary inertia (the lumped beams are "
                   "Euler-Bernoulli)"] = effects["Euler-Bernoulli shafts"]
    name, size = max(candidates.items(), key=lambda kv: abs(kv[1]))
    parts.append(f"Largest contribution ({size:+.1%}): {name}.")
    return " ".join(parts)


# ------------------------------------------------------------------ variants

def series_lpt_config(cfg: RotorConfig, fe_cfg):
    """The physical reading of the lumped LPT shaft: the config's B2/B5 in series with a
    solid steel shaft of E_s I_s between the B2 and B5 planes (the rest unchanged).
    For a description with one flexible shaft: its pin supports and EI."""
    shaft = next(iter(cfg.flexible_shafts.values()))
    b2, b5 = cfg.supports[shaft.start_support].x, cfg.supports[shaft.end_support].x
    sections = []
    steel = fe_cfg.materials.get("steel") or max(fe_cfg.materials.values(),
                                                 key=lambda mat: mat.density)
    d = (64 * shaft.EI / (math.pi * steel.E)) ** 0.25
    for s in fe_cfg.sections["LP"]:
        if s.x_start < b5 and s.x_end > b2 and s.name == "lpt_rotor":
            sections.append(replace(s, name="lpt_stub", x_end=b2))
            sections.append(replace(s, name="lpt_shaft", x_start=b2, x_end=b5,
                                    tube=TubeSection(d, 0.0, steel)))
        else:
            sections.append(s)
    return replace(fe_cfg, lpt_shaft="series_shaft",
                   sections={**fe_cfg.sections, "LP": tuple(sections)}, reduction_modes=0)


def variant_systems(cfg: RotorConfig, fe_cfg) -> dict:
    """name -> (description, builder(rotor or None) -> RotorSystem)."""
    eb = build_fe(cfg, replace(fe_cfg, shear=False, rotary_inertia=False, reduction_modes=0))
    added = build_fe(cfg, replace(fe_cfg, shaft_mass="added", reduction_modes=0))
    out = {
        "massless shafts": ("FE stiffness condensed to the disc DOFs (Guyan) with the lumped "
                            "disc masses: differs from the lumped model by statics only",
                            lambda r: massless_shafts(added, r)),
        "Euler-Bernoulli shafts": ("FE without shear deformation and rotary inertia",
                                   lambda r: eb if r is None else rotor_alone(eb, r)),
        "shaft mass added": ("shaft mass on top of the lumped disc masses (shaft_mass: added)",
                             lambda r: added if r is None else rotor_alone(added, r)),
    }
    if len(cfg.flexible_shafts) == 1 and "lpt_rotor" in [s.name for s in fe_cfg.sections["LP"]]:
        series = build_fe(cfg, series_lpt_config(cfg, fe_cfg))
        out["LPT shaft in series"] = (
            "config B2/B5 in series with a solid steel LPT shaft of E_s I_s (physical reading)",
            lambda r: series if r is None else rotor_alone(series, r))
    return out


# ------------------------------------------------------------------ report

@dataclass
class ValidationReport:
    cfg: RotorConfig
    lumped: RotorSystem
    fe: RotorSystem
    cases: dict[str, CaseComparison]
    static_ratios: np.ndarray
    figures: dict[str, str] = field(default_factory=dict)

    @property
    def accepted(self) -> bool:
        return self.cases["coupled"].accepted

    def to_dict(self) -> dict:
        out = {"config": self.cfg.source, "model_fe_dof": self.fe.n_dof,
               "acceptance": {"relative_error_max": ACCEPT_REL, "relative_error_goal": GOAL_REL,
                              "mac_min": ACCEPT_MAC, "modes": N_COMPARED,
                              "applies_to": "coupled"},
               "accepted": self.accepted}
        for key, case in self.cases.items():
            out[key] = [p.to_dict() for p in case.pairs]
        out["characters"] = {key: {"analytical": [p.analytical_character for p in c.pairs],
                                   "fe": [p.fe_character for p in c.pairs]}
                             for key, c in self.cases.items()}
        out["variants"] = {key: {v.name: {"description": v.description,
                                          "fe_hz": v.frequencies_hz, "mac": v.macs}
                                 for v in c.variants} for key, c in self.cases.items()}
        out["static_stiffness_ratio"] = [float(x) for x in self.static_ratios[::2]]
        out["mapping"] = mapping_numbers(self.cfg, self.fe)
        out["figures"] = self.figures
        return out

    def markdown(self) -> str:
        return render_markdown(self)

    def write(self, output_dir) -> dict[str, Path]:
        out = Path(output_dir)
        out.mkdir(parents=True, exist_ok=True)
        paths = {}
        for key, case in self.cases.items():
            for model, result in (("analytical", case.analytical), ("fe", case.fe)):
                name = f"{key}_{model}_modes.png"
                paths[name] = result.plot(out / name, n_modes=N_COMPARED)
                self.figures[f"{key}_{model}"] = name
        paths["report"] = out / "validation.md"
        paths["report"].write_text(self.markdown())
        paths["json"] = out / "validation.json"
        paths["json"].write_text(json.dumps(self.to_dict(), indent=1))
        return paths


def mapping_numbers(cfg: RotorConfig, fe: RotorSystem) -> dict:
    fe_cfg = fe_config_of(cfg)
    extra = equivalent_bearings(cfg) if fe_cfg.lpt_shaft == "equivalent_bearings" else {}
    shafts = [e for e in fe.elements if isinstance(e, ShaftElement)]
    by_section: dict[str, float] = {}
    for e in shafts:
        key = e.name.split(".")[1]
        by_section[key] = by_section.get(key, 0.0) + e.mass
    return {"lpt_shaft": fe_cfg.lpt_shaft, "shaft_mass": fe_cfg.shaft_mass,
            "bearing_stiffness_added_N_per_m": extra,
            "bearing_stiffness_N_per_m": {k: cfg.supports[k].ky + v for k, v in extra.items()},
            "section_mass_kg": by_section,
            "disc_mass_kg": {k: d.mass for k, d in fe.discs.items()},
            "lumped_disc_mass_kg": {k: d.mass for k, d in cfg.discs.items()}}


def validate(cfg: RotorConfig, n_modes: int = N_COMPARED) -> ValidationReport:
    """Compare the lumped and the FE model of `cfg` (which must have an fe: section)."""
    fe_cfg = fe_config_of(cfg)
    lumped = build_lumped(cfg)
    fe = build_fe(cfg, replace(fe_cfg, reduction_modes=0))
    variants = variant_systems(cfg, fe_cfg)
    ref = lumped.discs
    extra = n_modes + 3                   # spare modes for shape matching
    cases = {}
    for key, (title, fig, rotor) in CASES.items():
        a_sys = lumped if rotor is None else rotor_alone(lumped, rotor)
        f_sys = fe if rotor is None else rotor_alone(fe, rotor)
        a = standstill_modes(a_sys, min(extra, a_sys.n_dof // 2), ref)
        f = standstill_modes(f_sys, extra, ref)
        case = CaseComparison(key, title, fig, a, f, compare_modes(a, f, n_modes))
        for vname, (desc, make) in variants.items():
            v_sys = make(rotor)
            v_res = standstill_modes(v_sys, min(extra, v_sys.n_dof // 2), ref)
            freqs, macs = ordered_frequencies(a, v_res, n_modes)
            case.variants.append(Variant(vname, desc, freqs, macs))
        for pair in case.pairs:
            if not pair.meets:
                pair.why = explain(pair, case, a_sys, fe, fe_cfg, rotor)
        cases[key] = case
    return ValidationReport(cfg, lumped, fe, cases, static_mismatch(fe, lumped))


# ------------------------------------------------------------------ markdown

def _pct(x: float) -> str:
    return f"{x * 100:+.2f} %"


def _case_table(case: CaseComparison) -> list[str]:
    lines = ["| mode | analytical [Hz] | FE [Hz] | rel. error | MAC | analytical character | "
             "FE character | meets |", "|---|---|---|---|---|---|---|---|"]
    for p in case.pairs:
        lines.append(f"| {p.mode} | {p.analytical_hz:.2f} | {p.fe_hz:.2f} | "
                     f"{_pct(p.relative_error)} | {p.mac:.3f} | {p.analytical_character} | "
                     f"{p.fe_character} | {'yes' if p.meets else 'no'} |")
    return lines


def _variant_table(case: CaseComparison) -> list[str]:
    head = ("| FE variant | " + " | ".join(f"mode {p.mode} [Hz] (err, MAC)" for p in case.pairs)
            + " |")
    lines = [head, "|---|" + "---|" * len(case.pairs)]
    lines.append("| **FE (default)** | " + " | ".join(
        f"{p.fe_hz:.2f} ({_pct(p.relative_error)}, {p.mac:.3f})" for p in case.pairs) + " |")
    for v in case.variants:
        cells = [f"{f:.2f} ({_pct(f / p.analytical_hz - 1)}, {m:.3f})"
                 for f, m, p in zip(v.frequencies_hz, v.macs, case.pairs)]
        lines.append(f"| {v.name} | " + " | ".join(cells) + " |")
    return lines


def render_markdown(r: ValidationReport) -> str:
    m = mapping_numbers(r.cfg, r.fe)
    lines = ["# Validation: analytical (lumped) vs finite-element model", "",
             f"Config: `{r.cfg.source}`. Lumped model: {r.lumped.n_dof} DOF (paper Eq. 9); "
             f"FE model: {r.fe.n_dof} DOF, Timoshenko shaft elements. Undamped standstill modes "
             f"of the y bending plane (the z plane is identical with isotropic supports).", "",
             f"Acceptance (coupled system, first {N_COMPARED} modes): |relative error| <= "
             f"{ACCEPT_REL:.0%} (goal {GOAL_REL:.0%}), MAC at the disc DOFs >= {ACCEPT_MAC}, "
             f"same mode character. **Result: {'met' if r.accepted else 'NOT met'}.**", ""]
    for key, case in r.cases.items():
        lines += [f"## {case.title} (paper {case.figure})", ""] + _case_table(case) + [""]
        missed = [p for p in case.pairs if not p.meets]
        if missed:
            lines += ["Why:", ""] + [f"- mode {p.mode}: {p.why}" for p in missed] + [""]
        lines += [f"Mode shapes: ![analytical]({key}_analytical_modes.png) "
                  f"![FE]({key}_fe_modes.png)", "",
                  "Which assumption matters how much (FE variants, each changing one thing; "
                  "mode i of the variant, its MAC with analytical mode i):", ""]
        lines += _variant_table(case) + [""]
    added = m["bearing_stiffness_added_N_per_m"]
    lam = r.static_ratios[::2]
    lines += ["## How the two models map", "",
              "- Rigid bodies of the lumped model (fan shaft with D1, LPT rotor with D2, HP hubs) "
              "are stiff, nearly massless FE tubes; their mass is in the discs.",
              "- The massless Euler-Bernoulli coupling and HP shaft are steel Timoshenko tubes, "
              "their outer diameters fitted so that the FE stiffness condensed to the disc DOFs "
              "matches the lumped K (`rig_nodes.model.fe_fit.fit_sections`).",
              f"- Static stiffness at the disc DOFs, FE/lumped, per K-orthogonal load pattern: "
              f"{', '.join(f'{x:.3f}' for x in lam)} (1 = identical). Patterns away from 1 are "
              f"what a Timoshenko tube cannot match in an Euler-Bernoulli beam: its shear "
              f"flexibility softens S-bending relative to translation.",
              "- The paper's pinned LPT shaft (Eq. 8, chord on the bearing line, in parallel "
              "with B2/B5) stores exactly the energy of two springs 3EI/a³ at its pins: "
              + (", ".join(f"{k} +{v:.4g} N/m" for k, v in added.items())
                 + f" are added to the FE bearings (LPT rotor rigid): mapping `{m['lpt_shaft']}`."
                 if added else f"mapping `{m['lpt_shaft']}`: the config's bearings in series with "
                 f"the FE LPT shaft."),
              f"- Shaft mass (`{m['shaft_mass']}`): "
              + ", ".join(f"{k} {v:.3f} kg" for k, v in m["section_mass_kg"].items())
              + "; FE disc masses "
              + ", ".join(f"{k} {v:.3f}" for k, v in m["disc_mass_kg"].items())
              + " kg (lumped "
              + ", ".join(f"{k} {v:g}" for k, v in m["lumped_disc_mass_kg"].items())
              + " kg).",
              "- What cannot be matched: a physical LPT shaft in series with the config's B2/B5 "
              "is softer than either alone; the row 'LPT shaft in series' above shows the "
              "frequencies the rig would have if the lumped LPT shaft were read that way.", ""]
    return "\n".join(lines) + "\n"
