"""Simulator parameters: one schema for the core, the ROS node and the CLI.

The node reads them from a `ros__parameters` YAML (config/simulator.yaml);
every key is declared here once with its default, range, unit and meaning,
and validated once, by `sim_config`.
"""

from __future__ import annotations

from dataclasses import dataclass

from rig_nodes import validation as v
from rig_nodes.model.modal import RAD_S_PER_RPM

# name: (default, low, high, unit, meaning); None bounds are open.
# Why these ranges: sample rates of vibration DAQs run from trend logging (100 Hz) to
# transient recorders (1 MHz); a block is at most 1e5 samples (a few MB of output);
# shaft speeds up to 50,000 r/min (and at most MAX_ANGLE_PER_SAMPLE per sample, below);
# drive lags up to 100 s and accelerations 1e-3..1e6 r/min/s cover a slow hydraulic
# turning gear to an instant step; probe gain errors of 1e-3..1e3 and noise or runout
# up to 1 mm exceed any eddy-current probe's linear range (~2 mm). Relations between
# them (cutoff vs Nyquist, initial speed vs sample rate, lag vs sample) are checked in
# sim_config.
PARAMS: dict[str, tuple] = {
    "sample_rate_hz": (20000.0, 100.0, 1.0e6, "Hz", "probe / bearing-force sample rate"),
    "block_size": (2000, 1, 100000, "samples", "samples per published block"),
    "lp_initial_rpm": (0.0, 0.0, 50000.0, "r/min", "LP speed at t = 0"),
    "hp_initial_rpm": (0.0, 0.0, 50000.0, "r/min", "HP speed at t = 0"),
    "lp_time_constant_s": (0.2, 0.0, 100.0, "s", "LP drive: first-order lag to the setpoint"),
    "hp_time_constant_s": (0.2, 0.0, 100.0, "s", "HP drive: first-order lag to the setpoint"),
    "lp_max_accel_rpm_per_s": (500.0, 1e-3, 1e6, "r/min/s", "LP drive acceleration limit"),
    "hp_max_accel_rpm_per_s": (750.0, 1e-3, 1e6, "r/min/s", "HP drive acceleration limit"),
    "modal_cutoff_hz": (600.0, 0.0, 1e7, "Hz",
                        "modes above are quasi-static (0 = integrate every mode)"),
    # (below 0.1 r/min a run-up would re-diagonalise thousands of times per second)
    "rebase_speed_step_rpm": (15.0, 0.1, 1e4, "r/min",
                              "re-diagonalise when a shaft speed has moved this much"),
    "refresh_samples": (64, 1, 100000, "samples", "how often speed-dependent coefficients update"),
    "probe_gain": (1.0, 1e-3, 1e3, "1", "probe sensitivity relative to nominal"),
    "probe_noise_um_rms": (0.0, 0.0, 1e3, "um", "white noise on each probe, RMS"),
    "probe_runout_um_0pk": (0.0, 0.0, 1e3, "um",
                            "electrical runout (1x and 2x of the probe's shaft, 0-pk each)"),
    "seed": (0, 0, 2**31 - 1, "1", "seed of noise and runout phases"),
}
INTEGER = {"block_size", "refresh_samples", "seed"}
# Largest shaft angle per sample, rad (12.6 samples per revolution). The kernel
# advances e^{iΨ} by a Taylor series (truncation ~1e-7 rad per step here, 1e-10 below
# 0.1 rad) and books at most one keyphasor event per step (needs < 2π).
MAX_ANGLE_PER_SAMPLE = 0.5


def max_speed_rpm(sample_rate_hz: float) -> float:
    """Highest shaft speed (r/min) the simulator integrates at this sample rate."""
    return MAX_ANGLE_PER_SAMPLE * sample_rate_hz / RAD_S_PER_RPM


@dataclass(frozen=True)
class SimConfig:
    sample_rate_hz: float = 20000.0
    block_size: int = 2000
    initial_speed: tuple[float, float] = (0.0, 0.0)        # rad/s (LP, HP)
    time_constant: tuple[float, float] = (0.2, 0.2)        # s
    max_accel: tuple[float, float] = (500 * RAD_S_PER_RPM, 750 * RAD_S_PER_RPM)   # rad/s²
    modal_cutoff_hz: float | None = 600.0
    rebase_speed_step: float = 15 * RAD_S_PER_RPM           # rad/s
    refresh_samples: int = 64
    probe_gain: float = 1.0
    probe_noise_um_rms: float = 0.0
    probe_runout_um_0pk: float = 0.0
    seed: int = 0

    @property
    def dt(self) -> float:
        return 1.0 / self.sample_rate_hz


def sim_config(params: dict | None = None, where: str = "simulator") -> SimConfig:
    """Validate a flat parameter dict (unknown keys rejected) into a SimConfig."""
    params = dict(params or {})
    v.check_keys(where, params, (), tuple(PARAMS))
    p = {}
    for key, (default, low, high, unit, _) in PARAMS.items():
        value = params.get(key, default)
        p[key] = v.number(f"{where}.{key}", value, low=low, high=high, unit=unit,
                          integer=key in INTEGER)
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
    return "\n".join(f"{k}: default {d!r} {u}, {low:g}..{high:g} — {m}"
                     for k, (d, low, high, u, m) in PARAMS.items())

