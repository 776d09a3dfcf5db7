"""``rig export BAG --format csv|parquet|hdf5``: a bag's waveforms and order tracks as tables.

One table per topic, pandas-friendly (tidy, one column per quantity, units in
the column names):

* a SampleBlock topic (/rig/probes, /rig/bearing_forces, /rig/shaft_block): wide,
  ``time_s`` (sim time of each sample) and one column per channel,
  ``<channel>_<unit>`` (e.g. ``D1_x_um``);
* /rig/order_tracks (the live analyzer's estimates): long, one row per estimate,
  ``time_s, order, channel, speed_rpm, amplitude_pkpk_<unit>, phase_lag_deg,
  quality`` (amplitudes pk-pk as the message carries them; quality bits as in
  rig_nodes/analysis/quality.py).

Formats: ``csv`` and ``parquet`` write one file per topic into the output folder
(``probes.csv``, ``order_tracks.parquet`` ...); ``hdf5`` writes one file with a
group per topic and a dataset per column (h5py; strings as UTF-8; the
group's ``columns`` attribute gives the column order).  Other
topics are not tables of numbers and are left out (``--topics`` names the ones
wanted; a topic the bag does not have, or that is not exportable, is refused).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rig_nodes.bag.reader import BagReader
from rig_nodes.errors import RigError

FORMATS = ("csv", "parquet", "hdf5")
SAMPLE_BLOCK_TYPE = "rig_interfaces/msg/SampleBlock"
ORDER_TRACKS_TYPE = "rig_interfaces/msg/OrderTrackArray"
EXPORTABLE = (SAMPLE_BLOCK_TYPE, ORDER_TRACKS_TYPE)


def table_name(topic: str) -> str:
    """/rig/probes -> probes, /rig/order_tracks -> order_tracks, /a/b -> a_b."""
    parts = [p for p in topic.split("/") if p]
    if parts and parts[0] == "rig":
        parts = parts[1:]
    return "_".join(parts) or "root"


def exportable_topics(reader: BagReader) -> list[str]:
    return sorted(t.name for t in reader.topics.values() if t.type_name in EXPORTABLE)


def read_tables(bag, topics=None) -> dict[str, dict[str, np.ndarray]]:
    """{topic: {column: array}} of the exportable topics (module doc); `topics` None: all."""
    from rig_nodes.msgs import decode_order_track_array, decode_sample_block
    with BagReader(bag) as reader:
        available = exportable_topics(reader)
        wanted = available if topics is None else list(dict.fromkeys(topics))
        for t in wanted:
            if t not in reader.topics:
                raise RigError(f"--topics: {t!r} is not in bag {str(bag)!r} (exportable: "
                               f"{', '.join(available) or 'none'})")
            if t not in available:
                raise RigError(f"--topics: {t!r} ({reader.topics[t].type_name}) is not a "
                               f"table of numbers; exportable: {', '.join(available)}")
        if not wanted:
            raise RigError(f"bag {str(bag)!r} has no waveform or order-track topic to export")
        types = {t: reader.topics[t].type_name for t in wanted}
        blocks: dict[str, list] = {t: [] for t in wanted}
        for m in reader.messages(topics=wanted):
            if types[m.topic] == SAMPLE_BLOCK_TYPE:
                blocks[m.topic].append(decode_sample_block(m.data, m.topic))
            else:
                blocks[m.topic].append(decode_order_track_array(m.data, m.topic))
    return {t: (_waveform_table(t, blocks[t]) if types[t] == SAMPLE_BLOCK_TYPE
                else _order_track_table(blocks[t])) for t in wanted}


def _waveform_table(topic: str, blocks) -> dict[str, np.ndarray]:
    if not blocks:
        return {"time_s": np.zeros(0)}
    names, units = blocks[0].channel_names, blocks[0].units
    for b in blocks:
        if b.channel_names != names:
            raise RigError(f"{topic}: channels change within the bag ({names} -> "
                           f"{b.channel_names}); not one table")
    times = np.concatenate([b.t0 + np.arange(b.n_samples) * b.sample_period for b in blocks])
    data = np.concatenate([b.data for b in blocks])
    cols = {"time_s": times}
    for c, (name, unit) in enumerate(zip(names, units)):
        cols[f"{name}_{unit}" if unit else name] = data[:, c].copy()
    return cols


def _order_track_table(arrays) -> dict[str, np.ndarray]:
    rows = [(a.t, r) for a in arrays for r in a.tracks]
    units = sorted({r.unit for _, r in rows}) or ["um"]
    amp = f"amplitude_pkpk_{units[0]}" if len(units) == 1 else "amplitude_pkpk"
    cols = {"time_s": np.array([t for t, _ in rows], float),
            "order": np.array([r.order for _, r in rows], dtype=object),
            "channel": np.array([r.channel for _, r in rows], dtype=object),
            "speed_rpm": np.array([r.speed_rpm for _, r in rows], float),
            amp: np.array([r.amplitude_pkpk for _, r in rows], float),
            "phase_lag_deg": np.array([r.phase_lag_deg for _, r in rows], float),
            "quality": np.array([r.quality for _, r in rows], np.uint8)}
    if len(units) > 1:
        cols["unit"] = np.array([r.unit for _, r in rows], dtype=object)
    return cols


def export_bag(bag, fmt: str, output=None, topics=None) -> list[Path]:
    """Write the tables (module doc); returns the files written.  `output`: a folder for
    csv/parquet (default <bag>_export), a file for hdf5 (default <bag>.h5)."""
    if fmt not in FORMATS:
        raise RigError(f"--format = {fmt!r}: allowed: {', '.join(FORMATS)}")
    tables = read_tables(bag, topics)
    base = Path(bag)
    if fmt == "hdf5":
        out = Path(output) if output else base.with_name(base.name.removesuffix(".mcap") + ".h5")
        return [_write_hdf5(out, tables)]
    folder = Path(output) if output else base.with_name(base.name.removesuffix(".mcap")
                                                        + "_export")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise RigError(f"--output {str(folder)!r}: cannot be created ({exc.strerror})") from None
    written = []
    for topic, cols in tables.items():
        frame = _frame(cols)
        path = folder / f"{table_name(topic)}.{fmt}"
        if fmt == "csv":
            frame.to_csv(path, index=False)
        else:
            frame.to_parquet(path, index=False)
        written.append(path)
    return written


def _frame(cols: dict[str, np.ndarray]):
    import pandas as pd
    return pd.DataFrame(cols)


def _write_hdf5(path: Path, tables) -> Path:
    import h5py
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with h5py.File(path, "w") as f:
            for topic, cols in tables.items():
                g = f.create_group(table_name(topic))
                g.attrs["topic"] = topic
                g.attrs["columns"] = list(cols)      # HDF5 lists members by name, not order
                for name, values in cols.items():
                    if values.dtype == object:
                        g.create_dataset(name, data=values.astype(str).astype(object),
                                         dtype=h5py.string_dtype())
                    else:
                        g.create_dataset(name, data=values, compression="gzip")
    except OSError as exc:
        raise RigError(f"--output {str(path)!r}: cannot be written ({exc})") from None
    return path
