"""Envelope bandwidth of the order tracker: its meaning, its tuning, its defaults.

Envelope model (2-pole Vold-Kalman structural equation).  Each order's
complex envelope ``a`` follows ``a[t] - 2 a[t-1] + a[t-2] = w[t]`` with white
``w`` of variance ``q`` per real component; the probe noise has variance ``R``
(= 1, the tracker works in units of R).  The optimal smoother then minimises

    sum_t (y[t] - Re(sum_k a_k[t] exp(i theta_k[t])))**2 / R + sum_t |Delta^2 a[t]|**2 / q.

Bandwidth mapping.  For one order whose carrier turns fast compared with the
envelope, ``Re(a e^{i theta})`` carries on average half of ``|a|**2`` (the
cos/sin products average to 1/2), so the stationary smoother acts on the
envelope as the zero-phase low-pass

    H(f) = 1 / (1 + (32 / q) sin^4(pi f / fs)),

(``|1 - e^{-i w}|^4 = 16 sin^4(w/2)``, times 2 from the 1/2).  We define the
bandwidth B as the -3 dB point, ``H(B) = 1/sqrt(2)``, hence

    q = 32 sin^4(pi B / fs) / (sqrt(2) - 1),
    H(f) = 1 / (1 + (sqrt(2) - 1) (sin(pi f / fs) / sin(pi B / fs))^4).

H is flat to 4th order: an envelope component at B/3 is attenuated by 0.5 %.
The tests check H at B/2, B and 2B with sinusoidal amplitude modulation.

Settling.  For ``f << fs`` H is ``1 / (1 + (f / f0)^4)`` with
``f0 = B (sqrt 2 - 1)^(-1/4) = 1.246 B``; its impulse response decays like
``exp(-2 pi f0 |t| / sqrt 2) = exp(-5.54 B |t|)``, i.e. to 0.4 % after 1/B.
Estimates closer than ``SETTLE_BANDWIDTHS / B`` to the start or end of a run
lack part of that support and are flagged SETTLING.

Automatic bandwidth.  A filter of bandwidth B needs about 1/B to respond; for
an order sweeping at df/dt the envelope is resolved only if the order stays
inside one bandwidth during that time, (df/dt)/B <= B, i.e. B >= sqrt(df/dt)
-- the classic swept-filter constraint (R. B. Randall, *Frequency Analysis*,
Bruel & Kjaer 1987, swept-filter analysis: maximum sweep rate = B^2; for the
Kalman/Vold-Kalman tracker see Vold & Leuridan, SAE 931288, 1993, and
Feldbauer & Hoeldrich, DAFx 2000, for bandwidth vs transition time).  We use
``B = max(MIN_AUTO_BANDWIDTH_HZ, sqrt(max_k |df_k/dt|))``: as narrow as the
sweep allows, because a narrow B separates close orders and rejects noise.

Close orders.  The joint estimator separates two lines exactly while their
envelopes are linear over the smoother's window (the 2-pole model's null
space), however close the lines are; envelope curvature (a resonance) is
shared between lines in proportion to their filter weights.  An envelope
component at offset f from its own line is weighted 1/(1 + (sqrt2-1)(f/B)^4)
by its own filter; at a line separation of 2B a component midway (offset B)
gets the same weight from both lines, so lines closer than
``CLOSE_BANDWIDTHS * B`` (= 2B) are flagged ORDERS_TOO_CLOSE.  The smoother
spreads an error over about one settling time 1/B, during which the
separation changes by |d(f_i - f_j)/dt| / B; that is added to the threshold.
Because the measurement is real, each line also has a mirror at -f: any pair
with ``|f_i + f_j|`` below the threshold (including an order with itself:
2f) is flagged too, which covers standstill and very low speed.  The test
suite measures the error against the separation for a resonance crossing.

Minimum order frequency.  Below ``f = MIN_ORDER_BANDWIDTHS * B`` (= B) an
order and its own mirror line are closer than the resolvable 2B and its
carrier turns less than once per settling time: the data cannot tell its
envelope from a static offset, and at standstill not at all.  There the
order is not estimated (kalman.py: inactive, held at the prior; reported
with amplitude 0 and LOW_SNR) and it starts afresh when it speeds up again.

Record length.  A smoother of bandwidth B needs 1/B of data on each side of
an estimate (SETTLING otherwise), so on a record of T seconds the automatic
bandwidth is at least ``RECORD_BANDWIDTHS / T`` (= 4 / T): half of a short
record is then settled.  A one-second record gets B >= 4 Hz; runs of 8 s
and longer are not affected.
"""

from __future__ import annotations

import math

import numpy as np

SQRT2_MINUS_1 = math.sqrt(2.0) - 1.0
SETTLE_BANDWIDTHS = 1.0          # settling time = SETTLE_BANDWIDTHS / B
CLOSE_BANDWIDTHS = 2.0           # ORDERS_TOO_CLOSE when |f_i - f_j| < 2 B
MIN_AUTO_BANDWIDTH_HZ = 0.5      # floor of the automatic bandwidth
MIN_ORDER_BANDWIDTHS = 1.0       # orders below B (x this) are not estimated
RECORD_BANDWIDTHS = 4.0          # automatic B >= this / record length
MAX_BANDWIDTH_FRACTION = 0.02    # B must stay below 2 % of the estimation rate
DEFAULT_STREAM_BANDWIDTH_HZ = 2.0  # = sqrt(4 Hz/s): a 1xLP run-up 0 -> 7000 r/min in 30 s


def process_noise(bandwidth_hz: float, fs_hz: float) -> float:
    """Process-noise variance q (units of R) giving a -3 dB envelope bandwidth B."""
    return 32.0 * math.sin(math.pi * bandwidth_hz / fs_hz) ** 4 / SQRT2_MINUS_1


def envelope_response(f_hz, bandwidth_hz: float, fs_hz: float):
    """Zero-phase amplitude response H(f) of the envelope smoother (real, 0..1)."""
    ratio = np.sin(np.pi * np.asarray(f_hz, dtype=float) / fs_hz) \
        / math.sin(math.pi * bandwidth_hz / fs_hz)
    return 1.0 / (1.0 + SQRT2_MINUS_1 * ratio ** 4)


def noise_gain(bandwidth_hz: float, fs_hz: float) -> float:
    """(1/fs) * two-sided noise bandwidth of H^2: variance of each real component
    of the envelope estimate is ``2 * sigma^2 * noise_gain`` for white probe
    noise of variance sigma^2 at rate fs (sigma^2/2 per component from the
    carrier product, scaled by 2 to undo the 1/2 of the data term)."""
    f = np.linspace(0.0, min(fs_hz / 2.0, 40.0 * bandwidth_hz), 20001)
    h2 = envelope_response(f, bandwidth_hz, fs_hz) ** 2
    return float(2.0 * np.trapezoid(h2, f) / fs_hz)


def settling_time(bandwidth_hz: float) -> float:
    """Time (s) after which the smoother's impulse response has decayed to 0.4 %."""
    return SETTLE_BANDWIDTHS / bandwidth_hz


def auto_bandwidth(sweep_rate_hz_per_s: float, record_s: float | None = None) -> float:
    """Automatic bandwidth B = max(0.5 Hz, sqrt(sweep rate), 4 / record length)
    (see module doc); `record_s` None: a stream, no length limit."""
    b = max(MIN_AUTO_BANDWIDTH_HZ, math.sqrt(max(0.0, sweep_rate_hz_per_s)))
    if record_s is not None and record_s > 0.0:
        b = max(b, RECORD_BANDWIDTHS / record_s)
    return b


def auto_bandwidth_source(sweep_rate_hz_per_s: float, record_s: float | None = None) -> str:
    """How `auto_bandwidth` chose, for the result's meta and the report."""
    text = f"auto: max(0.5 Hz, sqrt(sweep rate {sweep_rate_hz_per_s:.3g} Hz/s)"
    if record_s is not None and record_s > 0.0:
        text += f", {RECORD_BANDWIDTHS:g} / record length {record_s:.3g} s"
    return text + ")"


def min_order_frequency(bandwidth_hz: float) -> float:
    """Lowest order frequency (Hz) the tracker estimates (see module doc)."""
    return MIN_ORDER_BANDWIDTHS * bandwidth_hz


def max_sweep_rate(order_freq_hz: np.ndarray, dt_s: float) -> float:
    """Largest sweep rate |df/dt| (Hz/s) of the order lines in a record.

    `order_freq_hz` is (n, K) on a uniform grid of step dt_s.  The rate is taken
    over 0.25 s baselines and its 99th percentile is used, so a few jittery
    angle samples (replayed keyphasor data) do not inflate it.
    """
    f = np.asarray(order_freq_hz, dtype=float)
    lag = max(1, int(round(0.25 / dt_s)))
    if f.shape[0] <= lag:
        return 0.0
    rate = np.abs(f[lag:] - f[:-lag]) / (lag * dt_s)
    return float(np.percentile(rate, 99.0))


def orders_too_close(freq_hz: np.ndarray, rate_hz_per_s: np.ndarray,
                     bandwidth_hz: float) -> np.ndarray:
    """(n, K) bool: order k is within the resolvable separation of another order
    or of a mirror line (see module doc).  freq, rate: (n, K) in Hz and Hz/s."""
    settle = settling_time(bandwidth_hz)
    base = CLOSE_BANDWIDTHS * bandwidth_hz
    diff = np.abs(freq_hz[:, :, None] - freq_hz[:, None, :])
    diff_rate = np.abs(rate_hz_per_s[:, :, None] - rate_hz_per_s[:, None, :])
    k = freq_hz.shape[1]
    diff[:, np.arange(k), np.arange(k)] = np.inf        # an order is not close to itself
    summ = np.abs(freq_hz[:, :, None] + freq_hz[:, None, :])
    sum_rate = np.abs(rate_hz_per_s[:, :, None] + rate_hz_per_s[:, None, :])
    return ((diff < base + diff_rate * settle).any(axis=2)
            | (summ < base + sum_rate * settle).any(axis=2))
