"""A campaign's output folder: manifest, journal of finished cases, Parquet dataset.

    DIR/campaign.json    what ran (the campaign's settings and fingerprint)
    DIR/cases.jsonl      one line per finished case, appended and fsync'ed as each
                         case comes back: a killed campaign loses no finished case
    DIR/dataset.parquet  one row per case (written from the journal at the end)
    DIR/summary.md       and its plots (summary.py)
    DIR/bags/case_NNNNN  bags of run cases, when kept

`--resume` reads the journal back: succeeded cases of the same campaign
(matching case fingerprints) are skipped; failed ones run again. A last line
cut by a kill is ignored. Without --resume the same campaign starts over in its
folder (the runner says how many finished cases that drops); a folder of another
campaign, or with other files, is refused.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from rig_nodes import validation as v
from rig_nodes.errors import RigError

MANIFEST = "campaign.json"
JOURNAL = "cases.jsonl"
DATASET = "dataset.parquet"
MAX_JOURNAL_BYTES = 1 << 30
# Columns first in the dataset, in this order; parameters, labels, metrics follow.
LEAD_COLUMNS = ("case", "name", "status", "error", "seed", "wall_time_s", "worker", "bag")


def _jsonable(x: Any) -> Any:
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _jsonable(val) for k, val in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(val) for val in x]
    if isinstance(x, np.generic):
        return _jsonable(x.item())
    return x


class CampaignStore:
    def __init__(self, folder: str | Path):
        self.folder = Path(folder)
        self.discarded = 0          # finished cases of an earlier run dropped (no --resume)

    @property
    def journal_path(self) -> Path:
        return self.folder / JOURNAL

    @property
    def dataset_path(self) -> Path:
        return self.folder / DATASET

    def prepare(self, campaign, resume: bool) -> dict[int, dict]:
        """Create or reopen the folder; the finished rows to keep (by case index)."""
        f = self.folder
        if f.exists() and not f.is_dir():
            raise v.fail("--out", str(f), "exists and is not a folder")
        manifest = f / MANIFEST
        self.discarded = 0
        if manifest.exists():
            try:
                old = json.loads(manifest.read_text())
            except (OSError, ValueError):
                raise v.fail("--out", str(f), f"its {MANIFEST} is not readable JSON; give "
                                              "another folder") from None
            if old.get("name") != campaign.name:
                raise v.fail("--out", str(f), f"holds the results of campaign "
                                              f"{old.get('name')!r}, not {campaign.name!r}; "
                                              "give another --out")
            if resume and old.get("fingerprint") != campaign.fingerprint:
                raise v.fail("--resume", str(f), f"holds campaign {old.get('name')!r} with "
                                                 f"other settings (fingerprint "
                                                 f"{old.get('fingerprint')} here, "
                                                 f"{campaign.fingerprint} in "
                                                 f"{campaign.source}); give another --out")
            if not resume:
                # the same campaign again, from the start (as rig analyze rewrites its
                # report); what is thrown away is said on stderr by the runner
                self.discarded = len(self.read_journal())
                for name in (JOURNAL, DATASET):
                    (f / name).unlink(missing_ok=True)
        elif f.is_dir() and any(f.iterdir()) and not resume:
            raise v.fail("--out", str(f), "is a folder with other files (no campaign.json); "
                                          "give an empty or new folder")
        try:
            f.mkdir(parents=True, exist_ok=True)
            manifest.write_text(json.dumps(campaign.to_dict(), indent=1) + "\n")
        except OSError as exc:
            raise v.fail("--out", str(f), f"cannot be written ({exc.strerror})") from None
        if not resume:
            self.journal_path.unlink(missing_ok=True)
            return {}
        return self.finished(campaign)

    def read_journal(self) -> list[dict]:
        p = self.journal_path
        if not p.exists():
            return []
        if p.stat().st_size > MAX_JOURNAL_BYTES:
            raise v.fail("--resume", str(p), f"larger than {MAX_JOURNAL_BYTES >> 20} MiB")
        entries = []
        for line in p.read_text(errors="replace").splitlines():
            try:
                e = json.loads(line)
            except ValueError:
                continue                 # a line cut by a kill mid-write
            if isinstance(e, dict) and isinstance(e.get("row"), dict):
                entries.append(e)
        return entries

    def rows(self, campaign) -> dict[int, dict]:
        """Every finished row of this campaign's cases in the journal (the last entry per
        case wins): what the dataset holds."""
        wanted = {c.index: campaign.case_fingerprint(c) for c in campaign.cases}
        rows: dict[int, dict] = {}
        for e in self.read_journal():
            i = e["row"].get("case")
            if wanted.get(i) == e.get("fingerprint"):
                rows[i] = e["row"]
        return rows

    def finished(self, campaign) -> dict[int, dict]:
        """Succeeded rows of this campaign's cases: what --resume keeps."""
        return {i: r for i, r in self.rows(campaign).items() if r.get("status") == "succeeded"}

    def append(self, fingerprint: str, row: dict) -> dict:
        """One finished case, on disk before the next one is taken; returns the row as the
        journal holds it (plain JSON types, NaN as None), so a resumed campaign's rows are
        the same as a fresh one's."""
        row = _jsonable(row)
        line = json.dumps({"fingerprint": fingerprint, "row": row}) + "\n"
        with open(self.journal_path, "a+b") as fh:
            # after a kill mid-write the file ends inside a line: start a new one, or this
            # row would be glued to the cut one and lost with it
            if fh.tell() > 0:
                fh.seek(-1, os.SEEK_END)
                if fh.read(1) != b"\n":
                    line = "\n" + line
            fh.write(line.encode())
            fh.flush()
            os.fsync(fh.fileno())
        return row

    def write_dataset(self, rows: list[dict]) -> Path:
        """The Parquet dataset: one row per case, columns the union over the rows."""
        import pyarrow as pa
        import pyarrow.parquet as pq
        rows = sorted(rows, key=lambda r: r["case"])
        columns: list[str] = [c for c in LEAD_COLUMNS]
        for prefix in ("param.", "label.", ""):
            for r in rows:
                for k in r:
                    if k not in columns and k.startswith(prefix):
                        columns.append(k)
        arrays = {}
        for c in columns:
            values = [r.get(c) for r in rows]
            kinds = {type(x) for x in values if x is not None}
            if kinds <= {int} and c not in ("wall_time_s",):
                arrays[c] = pa.array(values, type=pa.int64())
            elif kinds <= {int, float}:
                arrays[c] = pa.array([math.nan if x is None else float(x) for x in values],
                                     type=pa.float64())
            else:
                arrays[c] = pa.array(["" if x is None else str(x) for x in values],
                                     type=pa.string())
        table = pa.table(arrays)
        tmp = self.dataset_path.with_suffix(".parquet.tmp")
        try:
            pq.write_table(table, tmp)
            os.replace(tmp, self.dataset_path)
        except OSError as exc:
            raise RigError(f"dataset {str(self.dataset_path)!r}: cannot be written "
                           f"({exc.strerror})") from None
        return self.dataset_path
