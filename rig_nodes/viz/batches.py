"""What gets logged, as plain data: one batch = one ``send_columns`` call.

The logger (rig_logger.py) produces these from rig data; the sink (sink.py)
turns them into rerun columns.  Keeping them plain makes the conversion
testable without reading an .rrd back.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Timelines:
    """Index columns of a batch: sim time (s) always, integer speeds when known."""

    sim_time_s: np.ndarray
    lp_rpm: np.ndarray | None = None
    hp_rpm: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.sim_time_s)


@dataclass(frozen=True)
class ScalarBatch:
    path: str
    timelines: Timelines
    values: np.ndarray               # (n,)


@dataclass(frozen=True)
class StripBatch:
    """One 2-D line strip per row (orbits)."""

    path: str
    timelines: Timelines
    strips: np.ndarray               # (n, points, 2)


@dataclass(frozen=True)
class PointBatch:
    """One 2-D point per row (polar traces), coloured per row."""

    path: str
    timelines: Timelines
    positions: np.ndarray            # (n, 2)
    colors: np.ndarray               # (n, 4) uint8 RGBA


@dataclass(frozen=True)
class SeriesStyle:
    """Static legend name and colour of a scalar series (once per entity)."""

    path: str
    name: str
    color: tuple[int, int, int, int]


@dataclass(frozen=True)
class FlipY:
    """Static transform of a 2-D entity: +y drawn upwards (the viewer draws 2-D y down).

    The logged coordinates stay the physical ones (probe x, probe y in µm);
    only the display turns, so forward whirl (+y -> +z) runs counter-clockwise
    as on a rig's scope.
    """

    path: str


@dataclass(frozen=True)
class BarBatch:
    """One bar chart per row (a full spectrum: values against a fixed abscissa)."""

    path: str
    timelines: Timelines
    values: np.ndarray               # (n, bins)
    abscissa: np.ndarray             # (bins,)


@dataclass(frozen=True)
class CloudBatch:
    """A set of coloured 2-D points per row (a waterfall row)."""

    path: str
    timelines: Timelines
    positions: np.ndarray            # (sum(lengths), 2)
    colors: np.ndarray               # (sum(lengths), 4) uint8 RGBA
    lengths: np.ndarray              # (n,) points of each row
    radius: float = 0.5


Batch = ScalarBatch | StripBatch | PointBatch | BarBatch | CloudBatch | SeriesStyle | FlipY


def rows(batches: list[Batch]) -> dict[str, int]:
    """Rows per entity path in a list of batches (styles count 0)."""
    out: dict[str, int] = {}
    for b in batches:
        n = len(b.timelines) if hasattr(b, "timelines") else 0
        out[b.path] = out.get(b.path, 0) + n
    return out
