"""``rig export BAG --format csv|parquet|hdf5 [--topics ...]``: waveforms and order tracks
as tables (rig_nodes/bag/export.py)."""

from __future__ import annotations


def register(subparsers) -> None:
    from rig_nodes.bag.export import FORMATS
    p = subparsers.add_parser(
        "export", help="a bag's waveforms and order tracks as CSV, Parquet or HDF5 tables",
        description="One table per topic: SampleBlock topics (/rig/probes, ...) as time_s + "
                    "one column per channel (unit in the name), /rig/order_tracks one row "
                    "per estimate (time_s, order, channel, speed_rpm, amplitude_pkpk_<unit>, "
                    "phase_lag_deg, quality). csv/parquet: one file per topic in a folder; "
                    "hdf5: one file, a group per topic.")
    p.add_argument("bag", help="bag directory (or .mcap file)")
    p.add_argument("--format", required=True, choices=FORMATS, help="table format")
    p.add_argument("--topics", nargs="+", metavar="TOPIC",
                   help="topics to export (default: every waveform and order-track topic)")
    p.add_argument("--output", help="folder (csv, parquet; default <bag>_export) or file "
                                    "(hdf5; default <bag>.h5)")
    p.set_defaults(func=run)


def run(args) -> int:
    from rig_nodes.bag.export import export_bag
    from rig_nodes.cli.bag import _refusals
    try:
        files = export_bag(args.bag, args.format, args.output, args.topics)
    except _refusals() as exc:
        import sys
        text = str(exc) if not isinstance(exc, OSError) else \
            f"{exc.filename or 'bag'}: {exc.strerror or exc}"
        print(f"rig export: error: {text}", file=sys.stderr)
        return 2
    for path in files:
        print(path)
    return 0
