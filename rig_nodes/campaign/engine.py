"""Running a campaign's cases on Dask distributed.

By default an embedded `LocalCluster` of N worker processes (one thread each:
the cases are NumPy/numba-bound and hold the GIL) on this machine; with a
scheduler address, an existing cluster (`dask scheduler` + `dask worker`s on
any machines). The client sends each worker the base rotor mapping once
(`scatter`), then one small task per case; rows come back through the
scheduler, so the dataset is always written on the machine running `rig
campaign`, whatever disks the workers have. Each finished row is appended to
the journal before the next is taken (store.py), and the progress line is
updated.
"""

from __future__ import annotations

import math
import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Self, TextIO

from rig_nodes import validation as v
from rig_nodes.errors import RigError

MAX_WORKERS = 256
CONNECT_TIMEOUT_S = 10.0
WORKER_WAIT_S = 60.0
PROGRESS_INTERVAL_S = 1.0          # non-terminal stderr: at most one line a second


@dataclass
class EngineInfo:
    engine: str
    workers: int
    address: str


def make_tasks(campaign, out_dir, indices) -> list[dict]:
    """Plain-data tasks of the cases to run (what a worker needs, nothing more)."""
    base = campaign.base
    tasks = []
    texts: dict[str, tuple[str, str]] = {}
    for case in campaign.cases:
        if case.index not in indices:
            continue
        sets = [(list(keys), value) for keys, value in campaign.case_values(case).items()]
        tasks.append({
            "index": case.index, "name": case.name, "seed": case.seed, "kind": campaign.kind,
            "values": dict(case.values), "labels": dict(case.labels), "set": sets,
            "model": base.model, "lp_max_rpm": base.lp_max_rpm,
            "sweep_speeds": base.sweep_speeds,
            "schedule": case.schedule or base.schedule,
            **(_schedule_text(case.schedule or base.schedule, texts)
               if campaign.kind == "run" else {}),
            "duration_s": case.duration_s if case.duration_s is not None else base.duration_s,
            "faults": [dict(f) for f in (case.faults if case.faults is not None
                                         else base.faults)],
            "keep_bag": base.keep_bags, "orders": list(base.orders),
            "operating_range_rpm": base.operating_range_rpm,
            "bag_dir": str((out_dir / "bags" / f"case_{case.index:05d}").resolve()),
        })
    return tasks


def _schedule_text(schedule: str, cache: dict) -> dict:
    """The schedule file's name and text: a worker on another machine has no such file."""
    from pathlib import Path

    from rig_nodes.schedule.loader import read_schedule_file, resolve_schedule_path
    if schedule not in cache:
        path = Path(schedule) if schedule.endswith((".yaml", ".yml")) or "/" in schedule \
            else resolve_schedule_path(schedule)
        cache[schedule] = (path.stem, read_schedule_file(path))
    name, text = cache[schedule]
    return {"schedule_name": name, "schedule_text": text}


class Progress:
    """cases done, failed, rate, time left: one line on stderr (redrawn on a terminal)."""

    def __init__(self, name: str, total: int, already: int = 0, stream: TextIO | None = None):
        self.name, self.total, self.already = name, total, already
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty()
        self.done = self.failed = 0
        self.start = time.monotonic()
        self.last = 0.0

    def update(self, failed: bool, force: bool = False) -> None:
        self.done += 1
        self.failed += int(failed)
        self.draw(force)

    def draw(self, force: bool = False) -> None:
        now = time.monotonic()
        if not force and not self.tty and now - self.last < PROGRESS_INTERVAL_S \
                and self.done < self.total:
            return
        self.last = now
        elapsed = max(now - self.start, 1e-9)
        rate = self.done / elapsed
        left = (self.total - self.done) / rate if rate > 0 else float("nan")
        width = 24
        filled = int(width * (self.already + self.done) / max(self.already + self.total, 1))
        bar = "#" * filled + "-" * (width - filled)
        eta = "?" if math.isnan(left) else time.strftime("%H:%M:%S", time.gmtime(left))
        text = (f"campaign {self.name}: [{bar}] {self.already + self.done}/"
                f"{self.already + self.total} done, {self.failed} failed, {rate:.2f} cases/s, "
                f"{eta} left")
        if self.tty:
            self.stream.write("\r" + text + ("\n" if self.done >= self.total else ""))
        else:
            self.stream.write(text + "\n")
        self.stream.flush()


def check_workers(n: Any) -> int:
    return v.number("--workers", n, low=1, high=MAX_WORKERS, integer=True)


def check_scheduler(address: str) -> str:
    if not isinstance(address, str) or "://" not in address or len(address) > 300:
        raise v.fail("--scheduler", address, "must be a Dask scheduler address such as "
                                             "tcp://HOST:8786")
    return address


class Engine:
    """A Dask client (and the LocalCluster it owns, if any); a context manager."""

    def __init__(self, workers: int = 2, scheduler: str | None = None):
        self.workers, self.scheduler = workers, scheduler
        self.cluster: Any = None
        self.client: Any = None
        self._scattered: dict[int, tuple[dict, Any]] = {}

    def __enter__(self) -> Self:
        import logging

        from distributed import Client, LocalCluster
        # The cluster's own INFO lines would drown the progress line.
        for name in ("distributed", "distributed.worker", "distributed.scheduler",
                     "distributed.nanny", "distributed.core", "distributed.http.proxy"):
            logging.getLogger(name).setLevel(logging.ERROR)
        if self.scheduler:
            try:
                self.client = Client(self.scheduler, timeout=CONNECT_TIMEOUT_S)
            except OSError as exc:
                raise v.fail("--scheduler", self.scheduler, f"no Dask scheduler answers there "
                                                            f"({exc})") from None
            try:
                self.client.wait_for_workers(1, timeout=WORKER_WAIT_S)
            except TimeoutError:
                self.client.close()
                raise v.fail("--scheduler", self.scheduler, f"has no worker after "
                                                            f"{WORKER_WAIT_S:g} s; start "
                                                            "`dask worker ADDRESS`") from None
        else:
            # The worker processes start with SIGINT ignored (a Python child keeps an
            # ignored SIGINT): a Ctrl-C reaches the whole process group, and the workers'
            # own KeyboardInterrupt tracebacks would bury the one line of rig campaign,
            # which closes them itself.
            import signal
            previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
            try:
                # Worker logs at CRITICAL only: a worker that loses the scheduler while the
                # cluster closes (Ctrl-C) logs tracebacks; a case's own failure is its row.
                self.cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1,
                                            processes=True, dashboard_address=None,
                                            silence_logs=logging.CRITICAL)
            finally:
                signal.signal(signal.SIGINT, previous)
            self.client = Client(self.cluster)
        return self

    def __exit__(self, *exc) -> None:
        import contextlib
        for closer in (self.client, self.cluster):
            if closer is not None:
                # closing after an interrupt or a lost worker may fail: nothing left to do
                with contextlib.suppress(Exception):
                    closer.close()

    def info(self) -> EngineInfo:
        n = len(self.client.scheduler_info(n_workers=-1).get("workers", {}))
        return EngineInfo("dask", n, self.client.scheduler.address)

    def run(self, tasks: list[dict], base_raw: dict,
            on_row: Callable[[dict], None]) -> None:
        """Run every task; `on_row` sees each row as it arrives (any order)."""
        from distributed import as_completed

        from rig_nodes.campaign.cases import run_case
        if not tasks:
            return
        # Scattered once per engine and held until it closes: a second run on the same
        # client whose base had been released at the end of the first one saw its tasks
        # cancelled ("lost dependencies").
        held = self._scattered.get(id(base_raw))
        if held is None or held[0] is not base_raw:
            held = (base_raw, self.client.scatter(base_raw, broadcast=True))
            self._scattered[id(base_raw)] = held
        base = held[1]
        futures = self.client.map(run_case, tasks, base_raw=base, pure=False,
                                  key=[f"case-{t['index']}-{os.getpid()}-{time.time_ns()}"
                                       for t in tasks])
        by_key = {f.key: t for f, t in zip(futures, tasks)}
        for fut in as_completed(futures):
            task = by_key[fut.key]
            try:
                row = fut.result()
            except Exception as exc:   # noqa: BLE001 - a lost worker, an unpicklable result
                row = {"case": task["index"], "name": task["name"], "seed": task["seed"],
                       "status": "failed", "error": f"{type(exc).__name__}: {exc}"[:400],
                       "bag": "", "worker": "", "wall_time_s": float("nan")}
                row.update({f"param.{k}": x for k, x in task["values"].items()})
                row.update({f"label.{k}": x for k, x in task["labels"].items()})
                if task["kind"] == "run":
                    from rig_nodes.campaign.faults import fault_columns
                    row.update(fault_columns(task["faults"]))
            del fut
            on_row(row)


def require_dask() -> None:
    try:
        import distributed  # noqa: F401
    except ImportError:
        raise RigError("rig campaign needs dask distributed: pip install 'dask[distributed]' "
                       "pyarrow") from None
