"""Cost of the analysis of faulted runs: many orders (fractional and combination lines)
and the full spectrum / waterfall, on one core.

Record: the synthetic 25 s run-up of bench/analyzer.py (8 probes = 4 x/y stations at
20 kHz, LP 500 -> 7000 r/min, HP/LP drifting 1.6 -> 1.45: when it passes 1.5, near
16.7 s, 0.5xLP, 1/3xHP and 1xHP-1xLP are one line for about a second, and so are 2xHP and
3xLP, 2xLP and 2xHP-1xLP; the coincident pairs are printed).  Timed once each after a
warm-up that compiles the numba kernels:

* the offline tracker with the 4 default orders and with 10 orders (the defaults plus
  0.5xLP, 1/3xHP, 1xHP-1xLP, 2xLP+1xHP, 3xLP, 2xHP-1xLP);
* the waterfall of the 4 stations (1 s Hann windows every 0.5 s, |f| <= 500 Hz) with
  its main lines.

Figures last, one `name: value` per line; rtf = record duration / wall time.
"""

from __future__ import annotations

import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from analyzer import DURATION_S, FS, N_CHANNELS, ORDERS, run_up

from rig_nodes.analysis import track_orders
from rig_nodes.analysis.spectrum import waterfalls

MANY_ORDERS = ORDERS + ("0.5xLP", "1/3xHP", "1xHP-1xLP", "2xLP+1xHP", "3xLP", "2xHP-1xLP")


def main() -> None:
    names = [f"P{c // 2 + 1}_{'xy'[c % 2]}" for c in range(N_CHANNELS)]
    tw, sw, aw, _ = run_up(2.0)
    track_orders(sw, aw, FS, MANY_ORDERS, channel_names=names)
    waterfalls(sw, names, FS, aw, max_hz=500.0, orders=MANY_ORDERS)
    t, sig, angles, _ = run_up(DURATION_S)
    timings = {}
    for label, orders in (("4", ORDERS), ("10", MANY_ORDERS)):
        t0 = time.perf_counter()
        res = track_orders(sig, angles, FS, orders, channel_names=names)
        timings[label] = time.perf_counter() - t0
        print(f"{label} orders: {len(res)} estimates, coincident pairs "
              f"{len(res.coincidences())}, {timings[label]:.3f} s")
    t0 = time.perf_counter()
    wfs = waterfalls(sig, names, FS, angles, max_hz=500.0, orders=MANY_ORDERS)
    spectrum_s = time.perf_counter() - t0
    print(f"waterfall: {len(wfs)} stations x {len(wfs[0].times_s)} spectra, "
          f"{sum(len(w.lines) for w in wfs)} main lines, {spectrum_s:.3f} s")
    print(f"analyzer_offline_rtf_4_orders: {DURATION_S / timings['4']:.1f}")
    print(f"analyzer_offline_rtf_10_orders: {DURATION_S / timings['10']:.1f}")
    print(f"waterfall_4_stations_rtf: {DURATION_S / spectrum_s:.1f}")


if __name__ == "__main__":
    main()
