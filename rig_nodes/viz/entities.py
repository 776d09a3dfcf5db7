"""Entity paths, display names (with units) and colours of the rig's rerun recording.

One place decides where everything goes, so the logger, the blueprint and
the tests agree:

=================================================  ==========================================
``probes/<channel>``                               probe waveform, µm (Scalars)
``forces/<channel>``                               bearing force, N (Scalars)
``shafts/lp_rpm``, ``shafts/hp_rpm``               shaft speed, r/min (Scalars)
``orbits/<station>``                               last samples of ``<station>_x/_y``, µm
                                                   (LineStrips2D)
``orders/<channel>/<order>/amplitude_pkpk``        order amplitude, unit pk-pk (Scalars)
``orders/<channel>/<order>/phase_lag_deg``         Bently phase lag, deg 0..360 (Scalars)
``orders/<channel>/<order>/quality``               OrderTrack quality bit set (Scalars)
``orders/<channel>/<order>/polar``                 polar point, radius pk-pk, angle = lag
                                                   clockwise from the top (Points2D)
``spectra/<station>/full``                         full spectrum of x + i y: radius µm pk-pk
                                                   vs signed frequency Hz (f < 0 backward
                                                   whirl) (BarChart)
``spectra/<station>/waterfall``                    waterfall rows: points (frequency Hz, LP
                                                   speed Hz) coloured by radius (Points2D)
``model/campbell/...``                             Campbell diagram (static, 2-D)
``model/modes/<k>/...``                            mode shape k = 1, 2, 3 (static, 3-D)
=================================================  ==========================================

Timelines: ``sim_time`` (duration, s, from the message stamps) everywhere;
``lp_rpm`` / ``hp_rpm`` (integer r/min) also on shaft speeds and order tracks,
so Bode plots can be read against speed.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence

PROBES, FORCES, SHAFTS, ORBITS, ORDERS = "probes", "forces", "shafts", "orbits", "orders"
SPECTRA = "spectra"
SPECTRUM_KINDS = ("full", "waterfall")
MODEL = "model"
CAMPBELL = f"{MODEL}/campbell"
MODES = f"{MODEL}/modes"

SIM_TIME = "sim_time"
LP_RPM = "lp_rpm"
HP_RPM = "hp_rpm"
SHAFT_NAMES = ("lp", "hp")

ORDER_QUANTITIES = ("amplitude_pkpk", "phase_lag_deg", "quality", "polar")

_PLAIN = re.compile(r"^[A-Za-z0-9_.\-]+$")

# Colours (RGBA): a fixed palette per channel index, so a channel keeps its colour
# in every panel; the rotors in the model views are LP blue and HP red.
PALETTE = ((31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189),
           (140, 86, 75), (227, 119, 194), (127, 127, 127), (188, 189, 34), (23, 190, 207))
ROTOR_COLORS = {"LP": (31, 119, 180, 255), "HP": (214, 39, 40, 255)}
FLAGGED = (150, 150, 150, 110)   # order estimates with a quality flag set
# Static transform of 2-D entities (orbits, polar, Campbell): the viewer draws 2-D
# +y downwards; this draws it upwards while the logged coordinates stay physical.
FLIP_Y = ((1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, 1.0))


def part(name: str) -> str:
    """A channel/station/order name as one entity-path part (escaped if needed)."""
    if _PLAIN.match(name):
        return name
    import rerun as rr
    return rr.escape_entity_path_part(name)


def probe(channel: str) -> str:
    return f"{PROBES}/{part(channel)}"


def force(channel: str) -> str:
    return f"{FORCES}/{part(channel)}"


def shaft(name: str) -> str:
    return f"{SHAFTS}/{part(name)}_rpm"


def orbit(station: str) -> str:
    return f"{ORBITS}/{part(station)}"


def order(channel: str, order_name: str, quantity: str) -> str:
    if quantity not in ORDER_QUANTITIES:
        raise ValueError(f"quantity {quantity!r} not one of {ORDER_QUANTITIES}")
    return f"{ORDERS}/{part(channel)}/{part(order_name)}/{quantity}"


def spectrum(station: str, kind: str) -> str:
    if kind not in SPECTRUM_KINDS:
        raise ValueError(f"kind {kind!r} not one of {SPECTRUM_KINDS}")
    return f"{SPECTRA}/{part(station)}/{kind}"


def mode(k: int) -> str:
    return f"{MODES}/{k}"


def color(index: int, alpha: int = 255) -> tuple[int, int, int, int]:
    return (*PALETTE[index % len(PALETTE)], alpha)


def display_unit(unit: str) -> str:
    return {"um": "µm", "rad/s": "rad/s"}.get(unit, unit)


def waveform_name(channel: str, unit: str) -> str:
    return f"{channel} [{display_unit(unit)}]"


def order_names(channel: str, order_name: str, unit: str) -> dict[str, str]:
    """Legend names of an order track's series; amplitudes say pk-pk."""
    u = display_unit(unit)
    return {"amplitude_pkpk": f"{channel} {order_name} [{u} pk-pk]",
            "phase_lag_deg": f"{channel} {order_name} phase lag [deg]",
            "quality": f"{channel} {order_name} quality flags",
            "polar": f"{channel} {order_name} [{u} pk-pk, lag deg]"}


def stations(probe_channels: Iterable[str]) -> list[tuple[str, str, str]]:
    """(station, x channel, y channel) for every station with both ``_x`` and ``_y``."""
    names = list(probe_channels)
    out = []
    for name in names:
        if name.endswith("_x") and name[:-2] + "_y" in names:
            out.append((name[:-2], name, name[:-2] + "_y"))
    return out


def channel_colors(channels: Sequence[str]) -> dict[str, tuple[int, int, int, int]]:
    return {c: color(i) for i, c in enumerate(channels)}
