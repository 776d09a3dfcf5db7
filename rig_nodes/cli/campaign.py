"""``rig campaign FILE``: many model or run cases on Dask -> Parquet dataset and summary."""

from __future__ import annotations


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "campaign", help="run a test campaign (parameter study, Monte Carlo, fault dataset) "
                         "on Dask: Parquet dataset + summary.md",
        description="Runs every case of a campaign file (config/campaigns/*.yaml or a shipped "
                    "name such as b4_sensitivity) on Dask distributed: an embedded LocalCluster "
                    "of --workers processes, or an existing cluster (--scheduler). Writes "
                    "DIR/dataset.parquet (one row per case), DIR/summary.md with plots, "
                    "DIR/cases.jsonl (each finished case, as it finishes) and DIR/campaign.json. "
                    "A failing case is recorded with its error; the campaign goes on.")
    p.add_argument("file", help="campaign file, or the name of a shipped campaign")
    p.add_argument("--workers", type=float, default=2,
                   help="worker processes of the embedded LocalCluster (default 2)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on an existing Dask cluster, e.g. tcp://host:8786")
    p.add_argument("--out", metavar="DIR",
                   help="output folder (default: reports/campaigns/<name>/)")
    p.add_argument("--resume", action="store_true",
                   help="go on with the results in --out: succeeded cases are not run again")
    p.add_argument("--json", action="store_true",
                   help="end with a JSON object (cases, succeeded, failed, dataset, engine, "
                        "workers, wall_time_s)")
    p.set_defaults(func=run)


def run(args) -> int:
    import json
    import sys
    from pathlib import Path

    from rig_nodes.campaign.engine import check_scheduler, check_workers, require_dask
    from rig_nodes.campaign.runner import run_campaign
    from rig_nodes.campaign.spec import load_campaign

    workers = check_workers(args.workers)
    scheduler = check_scheduler(args.scheduler) if args.scheduler else None
    if args.out is not None:
        from rig_nodes.cli._common import output_dir
        output_dir("--out", args.out)
    require_dask()
    campaign = load_campaign(args.file)
    try:
        result = run_campaign(campaign, out_dir=Path(args.out) if args.out else None,
                              workers=workers, scheduler=scheduler, resume=args.resume)
    except KeyboardInterrupt:
        print(f"rig campaign: interrupted; finished cases are in "
              f"{args.out or 'the output folder'} (go on with --resume)", file=sys.stderr)
        return 130
    data = result.to_dict()
    if args.json:
        json.dump(data, sys.stdout, indent=1)
        sys.stdout.write("\n")
    else:
        print(f"campaign {campaign.name}: {data['cases']} cases, {data['succeeded']} succeeded, "
              f"{data['failed']} failed ({data['resumed']} from before) on {data['workers']} "
              f"Dask workers in {data['wall_time_s']:.1f} s")
        print(f"dataset: {data['dataset']}")
        print(f"summary: {data['summary']}")
    return 0 if data["failed"] == 0 else 1
