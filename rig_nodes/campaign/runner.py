"""`run_campaign`: a campaign file in, the dataset and summary out (what `rig campaign` does)."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

from rig_nodes.campaign.engine import Engine, Progress, make_tasks
from rig_nodes.campaign.spec import Campaign
from rig_nodes.campaign.store import CampaignStore
from rig_nodes.paths import REPORTS_DIR


@dataclass
class CampaignResult:
    campaign: Campaign
    out_dir: Path
    rows: list[dict]
    skipped: int                      # finished before (--resume)
    engine: str
    workers: int
    wall_time_s: float
    files: dict[str, Path] = field(default_factory=dict)
    interrupted: bool = False

    @property
    def succeeded(self) -> int:
        return sum(r.get("status") == "succeeded" for r in self.rows)

    @property
    def failed(self) -> int:
        return sum(r.get("status") != "succeeded" for r in self.rows)

    def to_dict(self) -> dict:
        return {"campaign": self.campaign.name, "kind": self.campaign.kind,
                "cases": len(self.campaign.cases), "finished": len(self.rows),
                "succeeded": self.succeeded, "failed": self.failed,
                "resumed": self.skipped, "dataset": str(self.files.get("dataset", "")),
                "summary": str(self.files.get("summary", "")), "out": str(self.out_dir),
                "engine": self.engine, "workers": self.workers,
                "wall_time_s": self.wall_time_s, "interrupted": self.interrupted}


def default_out_dir(campaign: Campaign) -> Path:
    return REPORTS_DIR / "campaigns" / campaign.name.replace(" ", "_")


def run_campaign(campaign: Campaign, *, out_dir: Path | None = None, workers: int = 2,
                 scheduler: str | None = None, resume: bool = False,
                 progress_stream=None, summary: bool = True) -> CampaignResult:
    start = time.perf_counter()
    out = Path(out_dir) if out_dir is not None else default_out_dir(campaign)
    store = CampaignStore(out)
    done = store.prepare(campaign, resume)
    if store.discarded:
        import sys
        print(f"rig campaign: starting over in {out}: {store.discarded} cases of an earlier "
              "run dropped (--resume keeps them)", file=progress_stream or sys.stderr)
    todo = {c.index for c in campaign.cases} - set(done)
    rows = list(done.values())
    tasks = make_tasks(campaign, out, todo)
    prints = {c.index: campaign.case_fingerprint(c) for c in campaign.cases}
    result = CampaignResult(campaign, out, rows, len(done), "dask", 0, 0.0)
    progress = Progress(campaign.name, len(tasks), len(done), progress_stream)

    def on_row(row: dict) -> None:
        row = store.append(prints[row["case"]], row)
        rows.append(row)
        progress.update(row.get("status") != "succeeded")

    try:
        with Engine(workers, scheduler) as engine:
            info = engine.info()
            result.workers = info.workers
            progress.draw(force=True)
            engine.run(tasks, campaign.base.rotor_raw, on_row)
    except KeyboardInterrupt:
        result.interrupted = True
    finally:
        result.wall_time_s = time.perf_counter() - start
        # The journal is the record: a Ctrl-C between a case's journal line and its entry
        # in `rows` must not leave the dataset a case short of what --resume will keep.
        rows[:] = list(store.rows(campaign).values())
        result.rows = rows
        if rows:
            result.files["dataset"] = store.write_dataset(rows)
            if summary:
                from rig_nodes.campaign.summary import write_summary
                result.files.update(write_summary(campaign, rows, out, result))
    if result.interrupted:
        raise KeyboardInterrupt
    return result
