"""Simulator parameters: one schema for the core, the ROS node and the CLI.

The node reads them from a `ros__parameters` YAML (config/simulator.yaml);
every key is declared here once with its default, range, unit and meaning,
and validated once, by `sim_config`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from rig_nodes import validation as v
from rig_nodes.parameters import SIM_CORE_PARAMS, Param
from rig_nodes.units import RAD_S_PER_RPM

#: The simulator's core parameters: name -> Param (default, range, unit, meaning), declared
#: once in the rig's parameter contract (rig_nodes/parameters.py, where the ranges are
#: argued); the node adds its own (pacing, model, schedule) there.
PARAMS: dict[str, Param] = {p.name: p for p in SIM_CORE_PARAMS}


def _default(name: str) -> Any:
    return PARAMS[name].default


def _rad_s(name: str) -> float:
    return float(_default(name)) * RAD_S_PER_RPM


# Largest shaft angle per sample, rad (12.6 samples per revolution). The kernel
# advances e^{iΨ} by a Taylor series (truncation ~1e-7 rad per step here, 1e-10 below
# 0.1 rad) and books at most one keyphasor event per step (needs < 2π).
MAX_ANGLE_PER_SAMPLE = 0.5


def max_speed_rpm(sample_rate_hz: float) -> float:
    """Highest shaft speed (r/min) the simulator integrates at this sample rate."""
    return MAX_ANGLE_PER_SAMPLE * sample_rate_hz / RAD_S_PER_RPM


@dataclass(frozen=True)
class SimConfig:
    """The core's configuration in SI (speeds rad/s); defaults are the schema's."""

    sample_rate_hz: float = _default("sample_rate_hz")
    block_size: int = _default("block_size")
    initial_speed: tuple[float, float] = (_rad_s("lp_initial_rpm"),      # rad/s (LP, HP)
                                          _rad_s("hp_initial_rpm"))
    time_constant: tuple[float, float] = (_default("lp_time_constant_s"),  # s
                                          _default("hp_time_constant_s"))
    max_accel: tuple[float, float] = (_rad_s("lp_max_accel_rpm_per_s"),    # rad/s²
                                      _rad_s("hp_max_accel_rpm_per_s"))
    modal_cutoff_hz: float | None = _default("modal_cutoff_hz") or None
    rebase_speed_step: float = _rad_s("rebase_speed_step_rpm")             # rad/s
    refresh_samples: int = _default("refresh_samples")
    probe_gain: float = _default("probe_gain")
    probe_noise_um_rms: float = _default("probe_noise_um_rms")
    probe_runout_um_0pk: float = _default("probe_runout_um_0pk")
    seed: int = _default("seed")

    @property
    def dt(self) -> float:
        return 1.0 / self.sample_rate_hz


def sim_config(params: dict | None = None, where: str = "simulator") -> SimConfig:
    """Validate a flat parameter dict (unknown keys rejected) into a SimConfig."""
    params = dict(params or {})
    v.check_keys(where, params, (), tuple(PARAMS))
    p = {key: param.validate(params.get(key, param.default), f"{where}.{key}")
         for key, param in PARAMS.items()}
    fs = p["sample_rate_hz"]
    for shaft in ("lp", "hp"):
        key = f"{shaft}_initial_rpm"
        if p[key] > max_speed_rpm(fs):
            raise v.fail(f"{where}.{key}", p[key],
                         f"must be <= {max_speed_rpm(fs):.0f} r/min at sample_rate_hz = {fs:g} "
                         f"({MAX_ANGLE_PER_SAMPLE:g} rad per sample)")
        key = f"{shaft}_time_constant_s"
        # The drive's explicit first-order step overshoots for 0 < tau < dt (0 = no lag).
        if 0 < p[key] < 1 / fs:
            raise v.fail(f"{where}.{key}", p[key],
                         f"must be 0 (no lag) or >= one sample, {1 / fs:g} s at "
                         f"sample_rate_hz = {fs:g}")
    cutoff = p["modal_cutoff_hz"]
    if cutoff > fs / 2:
        raise v.fail(f"{where}.modal_cutoff_hz", cutoff,
                     f"must be <= {fs / 2:g} Hz, the Nyquist frequency of sample_rate_hz = "
                     f"{fs:g}: a mode above cannot be sampled (0 = every mode)")
    return SimConfig(
        sample_rate_hz=p["sample_rate_hz"], block_size=p["block_size"],
        initial_speed=(p["lp_initial_rpm"] * RAD_S_PER_RPM, p["hp_initial_rpm"] * RAD_S_PER_RPM),
        time_constant=(p["lp_time_constant_s"], p["hp_time_constant_s"]),
        max_accel=(p["lp_max_accel_rpm_per_s"] * RAD_S_PER_RPM,
                   p["hp_max_accel_rpm_per_s"] * RAD_S_PER_RPM),
        modal_cutoff_hz=None if cutoff == 0 else cutoff,
        rebase_speed_step=p["rebase_speed_step_rpm"] * RAD_S_PER_RPM,
        refresh_samples=p["refresh_samples"], probe_gain=p["probe_gain"],
        probe_noise_um_rms=p["probe_noise_um_rms"],
        probe_runout_um_0pk=p["probe_runout_um_0pk"], seed=p["seed"])


def describe() -> str:
    """One line per parameter, for --help texts and docs."""
    return "\n".join(f"{p.name}: {p.describe()}" for p in PARAMS.values())

