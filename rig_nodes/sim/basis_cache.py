"""Modal bases computed once per rotor config and speed, kept in memory and on disk.

A run-up re-diagonalises the state matrix every time a shaft speed has moved
by the rebase tolerance (`Simulator._basis`). Those bases only depend on the
model, the unbalance set, the modal cutoff and the two speeds, so the speeds
of a moving rig are snapped to a lattice (spacing half the tolerance, see
`lattice_speeds`) and each lattice basis is an *exact* eigen-decomposition
computed once: the same run-up visits the same lattice nodes every time, and
a second run pays no eigen-solve at all. Steady holds use the exact basis at
the held speed (also cached), so steady-state results stay exact.

On disk: one table per (config hash, lattice spacing), an ``.npz`` of the
bases' arrays flattened (no pickle), under ``$RIG_CACHE_DIR`` or
``$XDG_CACHE_HOME/rig`` or ``~/.cache/rig``, subfolder ``sim-basis``. The hash
covers every matrix the bases are made of, the cutoff, numpy's version and
this format's version, so a stale table is never read. Writers merge what is
on disk with what they computed and replace the file atomically (temp file +
rename): concurrent writers can lose each other's new entries, never corrupt
a table. A table that cannot be read (truncated, wrong fields, non-finite,
inconsistent shapes) is ignored and rewritten. The folder is bounded by
``$RIG_CACHE_MAX_MB`` (default 512): the least recently used tables are
deleted first. ``RIG_CACHE_DIR=`` (empty) keeps the bases in memory only.
"""

from __future__ import annotations

import atexit
import contextlib
import hashlib
import os
import tempfile
import threading
import time
import zipfile
from collections import OrderedDict
from pathlib import Path

import numpy as np

from rig_nodes.sim.basis import ModalBasis, Operators, modal_basis

FORMAT_VERSION = 1
DEFAULT_MAX_MB = 512.0
SUBDIR = "sim-basis"
# Bases kept in memory per table, bytes (least recently used out first): the default
# run-up visits ~200 lattice nodes, 20 kB each for the lumped model, 280 kB for FE.
MEMORY_BYTES = 128e6
# New bases after which a table is written back (and at exit).
FLUSH_EVERY = 256
TABLE_SHARE = 0.25          # of the folder's bound, at most, for one table
ARRAY_FIELDS = ("lam", "dlam", "right", "left", "weight", "g_plus", "g_minus", "c_out",
                "trunc_lam", "trunc_out")


def cache_root() -> Path | None:
    """The folder of the rig's caches, or None when disabled (RIG_CACHE_DIR empty)."""
    explicit = os.environ.get("RIG_CACHE_DIR")
    if explicit is not None:
        return Path(explicit) if explicit.strip() else None
    xdg = os.environ.get("XDG_CACHE_HOME", "").strip()
    return (Path(xdg) if xdg else Path.home() / ".cache") / "rig"


def max_cache_bytes() -> float:
    text = os.environ.get("RIG_CACHE_MAX_MB", "")
    try:
        value = float(text) if text.strip() else DEFAULT_MAX_MB
    except ValueError:
        value = DEFAULT_MAX_MB
    return max(value, 0.0) * 1e6


def lattice_speeds(speeds: np.ndarray, spacing: float) -> tuple[float, float]:
    """The lattice node nearest to (Ω_LP, Ω_HP), rad/s: each within spacing/2."""
    return tuple(float(round(float(s) / spacing) * spacing) for s in speeds)  # type: ignore


def config_hash(ops: Operators, cutoff_hz: float | None) -> str:
    h = hashlib.sha256()
    h.update(f"v{FORMAT_VERSION} numpy {np.__version__} cutoff {cutoff_hz!r}".encode())
    for a in (ops.a0, *ops.minv_g, ops.bf, ops.out_map):
        arr = np.ascontiguousarray(a)
        h.update(f"{arr.dtype} {arr.shape}".encode())
        h.update(arr.tobytes())
    return h.hexdigest()[:32]


def _key(speeds: tuple[float, float]) -> str:
    return f"{speeds[0].hex()}/{speeds[1].hex()}"


def _entry_bytes(basis: ModalBasis) -> int:
    return sum(np.asarray(getattr(basis, f)).nbytes for f in ARRAY_FIELDS)


def _pack(bases: dict[str, ModalBasis]) -> dict[str, np.ndarray]:
    keys = sorted(bases)
    out: dict[str, np.ndarray] = {"keys": np.array(keys),
                                  "speeds": np.array([bases[k].speeds for k in keys])}
    for f in ARRAY_FIELDS:
        arrays = [np.asarray(getattr(bases[k], f)) for k in keys]
        ndim = arrays[0].ndim if arrays else 1
        out[f"{f}__shape"] = np.array([a.shape for a in arrays], dtype=np.int64).reshape(-1, ndim)
        out[f"{f}__data"] = (np.concatenate([a.ravel() for a in arrays]) if arrays
                             else np.zeros(0, complex))
    return out


def _unpack(data, n_state: int, n_out: int) -> dict[str, ModalBasis]:
    """Bases of a table; ValueError when anything is inconsistent."""
    keys = [str(k) for k in data["keys"]]
    speeds = np.asarray(data["speeds"], dtype=float)
    if speeds.shape != (len(keys), 2) or not np.all(np.isfinite(speeds)):
        raise ValueError("speeds")
    fields: dict[str, list[np.ndarray]] = {}
    for f in ARRAY_FIELDS:
        shapes = np.asarray(data[f"{f}__shape"], dtype=np.int64)
        flat = np.asarray(data[f"{f}__data"])
        if shapes.shape[0] != len(keys) or np.any(shapes < 0):
            raise ValueError(f)
        sizes = np.prod(shapes, axis=1)
        if int(sizes.sum()) != flat.size or not np.all(np.isfinite(flat)):
            raise ValueError(f)
        ends = np.cumsum(sizes)
        # copies, not views into the file's buffer: laid out in memory as a freshly
        # computed basis is, so BLAS takes the same path and the samples are bit-identical
        fields[f] = [flat[e - s:e].reshape(shape).copy() for e, s, shape
                     in zip(ends, sizes, shapes)]
    out = {}
    for i, key in enumerate(keys):
        parts = {f: fields[f][i] for f in ARRAY_FIELDS}
        k = parts["lam"].shape[0]
        t = parts["trunc_lam"].shape[0]
        expect = {"dlam": (2, k), "right": (n_state, k), "left": (k, n_state), "weight": (k,),
                  "g_plus": (2, k), "g_minus": (2, k), "c_out": (n_out, k),
                  "trunc_out": (n_out, t, 2)}
        if any(parts[f].shape != s for f, s in expect.items()) or _key(
                (float(speeds[i, 0]), float(speeds[i, 1]))) != key:
            raise ValueError(f"entry {key}")
        out[key] = ModalBasis(omega_lp=float(speeds[i, 0]), omega_hp=float(speeds[i, 1]),
                              **parts)
    return out


class BasisTable:
    """The bases of one (model, unbalances, cutoff, lattice spacing): memory, then disk,
    then an eigen-solve."""

    def __init__(self, ops: Operators, cutoff_hz: float | None, spacing: float):
        self.ops, self.cutoff_hz, self.spacing = ops, cutoff_hz, spacing
        self.name = f"{config_hash(ops, cutoff_hz)}-{spacing.hex()}"
        self.bases: OrderedDict[str, ModalBasis] = OrderedDict()
        self.new = 0                      # computed here, not yet on disk
        self.solves = 0                   # eigen-solves this table did
        self.memory_bytes = 0
        self.lock = threading.Lock()
        root = cache_root()
        self.path = None if root is None else root / SUBDIR / f"{self.name}.npz"
        self._load()

    # -------------------------------------------------------------- lookup
    def get(self, speeds: tuple[float, float]) -> ModalBasis:
        key = _key(speeds)
        with self.lock:
            basis = self.bases.get(key)
            if basis is not None:
                self.bases.move_to_end(key)
                return basis
        basis = modal_basis(self.ops, speeds[0], speeds[1], self.cutoff_hz)
        with self.lock:
            self.solves += 1
            self._keep(key, basis)
            self.new += 1
            due = self.new >= FLUSH_EVERY
        if due:
            self.flush()
        return basis

    def _keep(self, key: str, basis: ModalBasis) -> None:
        self.bases[key] = basis
        self.memory_bytes += _entry_bytes(basis)
        while self.memory_bytes > MEMORY_BYTES and len(self.bases) > 1:
            _, old = self.bases.popitem(last=False)
            self.memory_bytes -= _entry_bytes(old)

    # -------------------------------------------------------------- disk
    def _read(self) -> dict[str, ModalBasis]:
        if self.path is None or not self.path.is_file():
            return {}
        try:
            with np.load(self.path, allow_pickle=False) as data:
                return _unpack(data, 2 * self.ops.n, self.ops.out_map.shape[0])
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
            return {}                                 # unreadable: recomputed, rewritten

    def _load(self) -> None:
        stored = self._read()
        for key, basis in stored.items():
            self._keep(key, basis)
        if stored and self.path is not None:
            with contextlib.suppress(OSError):
                os.utime(self.path)                   # least recently used goes first

    def flush(self) -> None:
        """Merge the new bases into the table on disk (atomic replace), then bound the folder."""
        with self.lock:
            if self.path is None or not self.new:
                return
            mine = dict(self.bases)
            self.new = 0
        merged = {**self._read(), **mine}             # on disk first: they go first
        limit = max_cache_bytes()
        # One table takes at most a quarter of the folder's bound: the oldest entries go.
        sizes = {k: _entry_bytes(b) for k, b in merged.items()}
        total = sum(sizes.values())
        for key in list(merged):
            if total <= TABLE_SHARE * limit:
                break
            total -= sizes[key]
            del merged[key]
        if not merged:
            return                                    # not even one basis fits: memory only
        packed = _pack(merged)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(dir=self.path.parent, prefix=".tmp-", suffix=".npz")
            try:
                with os.fdopen(fd, "wb") as f:
                    np.savez(f, **packed)  # type: ignore[arg-type]
                os.replace(tmp, self.path)
            except BaseException:
                Path(tmp).unlink(missing_ok=True)
                raise
        except OSError:
            return                                    # a read-only or full disk: memory only
        prune(self.path.parent, limit, keep=self.path)


def prune(folder: Path, limit_bytes: float, keep: Path | None = None) -> None:
    """Delete the least recently used tables until the folder holds at most limit_bytes."""
    entries = []
    for p in folder.glob("*.npz"):
        try:
            st = p.stat()
        except OSError:
            continue                                  # deleted by another process meanwhile
        entries.append((st.st_mtime, st.st_size, p))
    total = sum(size for _, size, _ in entries)
    for _, size, p in sorted(entries, key=lambda e: e[0]):
        if total <= limit_bytes:
            break
        if keep is not None and p == keep:
            continue
        p.unlink(missing_ok=True)
        total -= size
    # temp files of writers killed mid-write (older than an hour)
    for p in folder.glob(".tmp-*"):
        with contextlib.suppress(OSError):
            if p.stat().st_mtime < time.time() - 3600:
                p.unlink(missing_ok=True)


_TABLES: dict[str, BasisTable] = {}
_TABLES_LOCK = threading.Lock()


def basis_table(ops: Operators, cutoff_hz: float | None, spacing: float) -> BasisTable:
    """The process-wide table of this model and spacing (simulators of one config share it)."""
    name = f"{config_hash(ops, cutoff_hz)}-{spacing.hex()}"
    root = cache_root()
    with _TABLES_LOCK:
        table = _TABLES.get(name)
        if table is None or table.path != (None if root is None
                                           else root / SUBDIR / f"{name}.npz"):
            table = _TABLES[name] = BasisTable(ops, cutoff_hz, spacing)
        return table


@atexit.register
def _flush_all() -> None:
    for table in list(_TABLES.values()):
        # at exit a cache write must never fail a run: the bases are only lost
        with contextlib.suppress(Exception):
            table.flush()
