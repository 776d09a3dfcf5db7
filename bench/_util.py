"""Shared helpers for the benchmark scripts (single core, best-of-N timing)."""

import os
import time

# One core: the goals are stated per core, and BLAS threads only add noise on
# the small matrices of a rotor model. Set before numpy is imported.
for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(var, "1")


def best_time(fn, repeat: int = 5) -> float:
    """Smallest wall time of `repeat` calls (the machine is shared and noisy)."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def print_figures(figures: dict) -> None:
    """The figures, last, one `name: value` line each."""
    for name, value in figures.items():
        print(f"{name}: {value:.6g}" if isinstance(value, float) else f"{name}: {value}")
