"""Batches -> a rerun `RecordingStream` (columnar ``send_columns``), and opening one.

`open_recording` makes the stream and connects it to where the data should
go: ``save`` (an .rrd file, no viewer -- headless, what tests use), ``spawn``
(start a local viewer) or ``serve`` (a gRPC server a remote viewer connects
to, plus optionally a web viewer).  The blueprint is attached as the
default so the viewer opens with the rig's panels.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import rerun as rr

from rig_nodes.errors import RigError, StorageError
from rig_nodes.viz import entities as ent
from rig_nodes.viz.batches import (
    BarBatch,
    Batch,
    CloudBatch,
    FlipY,
    PointBatch,
    ScalarBatch,
    SeriesStyle,
    StripBatch,
    Timelines,
)

APPLICATION_ID = "rig"
MODES = ("save", "spawn", "serve")


@dataclass
class RecordingTarget:
    mode: str = "save"
    path: Path | None = None          # save: the .rrd
    grpc_port: int | None = None      # serve: None = rerun's default (9876)
    web_viewer: bool = False          # serve: also serve the web viewer
    web_port: int | None = None
    uri: str = field(default="", init=False)   # serve: where viewers connect


def open_recording(target: RecordingTarget, blueprint=None,
                   recording_id: str | None = None) -> rr.RecordingStream:
    """A RecordingStream connected to `target`; RigError when the target is unusable."""
    if target.mode not in MODES:
        raise RigError(f"mode = {target.mode!r}: must be one of {', '.join(MODES)}")
    rec = rr.RecordingStream(APPLICATION_ID, recording_id=recording_id)
    if target.mode == "save":
        if target.path is None:
            raise RigError("path = None: save mode needs an .rrd path")
        path = Path(target.path)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            with open(path, "wb"):
                pass    # fail here, naming the file, rather than inside rerun's thread
        except OSError as exc:
            raise StorageError(f"path = {str(path)!r}: cannot write the .rrd there "
                           f"({exc.strerror})") from None
        rec.save(path, default_blueprint=blueprint)
    elif target.mode == "spawn":
        rec.spawn(default_blueprint=blueprint)
    else:
        target.uri = rec.serve_grpc(grpc_port=target.grpc_port, default_blueprint=blueprint)
        if target.web_viewer:
            rr.serve_web_viewer(web_port=target.web_port, open_browser=False,
                                connect_to=target.uri)
    return rec


def time_columns(tl: Timelines) -> list:
    cols = [rr.TimeColumn(ent.SIM_TIME, duration=np.asarray(tl.sim_time_s, float))]
    if tl.lp_rpm is not None:
        cols.append(rr.TimeColumn(ent.LP_RPM, sequence=tl.lp_rpm))
    if tl.hp_rpm is not None:
        cols.append(rr.TimeColumn(ent.HP_RPM, sequence=tl.hp_rpm))
    return cols


def _row(tl: Timelines, i: int) -> Timelines:
    def pick(a):
        return None if a is None else a[i:i + 1]
    return Timelines(tl.sim_time_s[i:i + 1], pick(tl.lp_rpm), pick(tl.hp_rpm))


class RerunSink:
    """Sends batches to one recording; counts rows per entity as it goes."""

    def __init__(self, rec: rr.RecordingStream):
        self.rec = rec
        self.rows: dict[str, int] = {}

    def send(self, batches: Iterable[Batch]) -> None:
        for b in batches:
            if isinstance(b, SeriesStyle):
                self.rec.log(b.path, rr.SeriesLines(names=b.name, colors=[b.color]),
                             static=True)
                continue
            if isinstance(b, FlipY):
                self.rec.log(b.path, rr.Transform3D(mat3x3=ent.FLIP_Y), static=True)
                continue
            n = len(b.timelines)
            if n == 0:
                continue
            if isinstance(b, BarBatch):
                # a bar chart is one tensor per row: one call per row (2 per second)
                for i in range(n):
                    self.rec.send_columns(b.path, indexes=time_columns(_row(b.timelines, i)),
                                          columns=rr.BarChart.columns(
                                              values=np.asarray(b.values[i], np.float32),
                                              abscissa=np.asarray(b.abscissa, float)))
                self.rows[b.path] = self.rows.get(b.path, 0) + n
                continue
            if isinstance(b, CloudBatch):
                columns = rr.Points2D.columns(
                    positions=b.positions, colors=b.colors,
                    radii=np.full(len(b.positions), b.radius, np.float32)).partition(
                    np.asarray(b.lengths, np.int32))
            elif isinstance(b, ScalarBatch):
                columns = rr.Scalars.columns(scalars=np.asarray(b.values, float))
            elif isinstance(b, StripBatch):
                columns = rr.LineStrips2D.columns(strips=list(b.strips)).partition(
                    np.ones(n, dtype=np.int32))
            elif isinstance(b, PointBatch):
                columns = rr.Points2D.columns(positions=b.positions, colors=b.colors)
            else:
                raise TypeError(f"not a batch: {b!r}")
            self.rec.send_columns(b.path, indexes=time_columns(b.timelines), columns=columns)
            self.rows[b.path] = self.rows.get(b.path, 0) + n

    def log_static(self, items: Iterable[tuple[str, object]]) -> None:
        for path, archetype in items:
            self.rec.log(path, archetype, static=True)

    def close(self) -> None:
        """Flush everything to the sink (the .rrd is complete, with its footer, after this)."""
        self.rec.flush()
        self.rec.disconnect()
