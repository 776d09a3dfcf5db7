"""Joint Vold-Kalman-class order tracking: offline smoother and streaming tracker.

Pipeline (shared by both modes): anti-alias FIR + decimation to a few times
the highest order frequency (decimation.py) -> joint multi-order Kalman filter
over the decimated samples, one gain for all channels (kalman.py) -> outputs
every `output_every`-th decimated step (aligned to the global sample count):

* offline (`track_orders`): one backward pass over the whole record, i.e. the
  exact fixed-interval (zero-phase) smoother == global Vold-Kalman LS solve;
* streaming with ``lag_s > 0``: the smoother is run over segments of
  S = ceil(lag_s * fs_est) decimated steps aligned to the global step index;
  when segment m+1 is complete, a backward pass from its end produces the
  estimates of segment m, which therefore see between S and 2S-1 steps of
  future data.  ``lag_s`` is that minimum look-ahead, ``max_latency_s`` the
  longest wait.  Because segments, decimation phase and output instants all
  hang on global indices, the output does not depend on the input blocking;
* streaming with ``lag_s = 0``: the causal Kalman filter estimate x_{t|t}.

Streaming input is batched (>= 50 ms by default) before it enters the
pipeline; this only moves the moment estimates are returned.

Bandwidth, settling and flag thresholds are defined in bandwidth.py.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from rig_nodes import validation
from rig_nodes.analysis import bandwidth as bw
from rig_nodes.analysis import inputs
from rig_nodes.analysis.coincidence import merge_map
from rig_nodes.analysis.decimation import (
    OVERSAMPLING,
    DecimationPlan,
    StreamingDecimator,
    plan_decimation,
)
from rig_nodes.analysis.error_bound import CausalCloseOrderBound
from rig_nodes.analysis.kalman import DIFFUSE_PRIOR, KalmanOrderEstimator
from rig_nodes.analysis.order_spec import Order, coefficient_matrix, parse_orders, shafts_of
from rig_nodes.analysis.quality import Quality
from rig_nodes.analysis.result import OrderTrackResult
from rig_nodes.errors import RigError

DEFAULT_OUTPUT_RATE_HZ = 100.0
DEFAULT_MAX_SHAFT_RPM = 12000.0     # streaming default passband: top harmonic at this speed
MIN_PASSBAND_HZ = 50.0
PASSBAND_MARGIN = 1.1               # offline: passband = 1.1 x highest order frequency seen
DEFAULT_LOW_SNR_PHASE_DEG = 5.0     # LOW_SNR when the phase 1-sigma exceeds this
DEFAULT_BATCH_S = 0.05              # streaming: run the pipeline on >= 50 ms of input
METHODS = ("kalman", "ls")


@dataclass(frozen=True)
class TrackerSetup:
    """Everything fixed for one tracker; derived once from the user's arguments."""

    fs_hz: float
    orders: tuple[Order, ...]
    shafts: tuple[str, ...]
    channel_names: tuple[str, ...]
    unit: str
    bandwidth_hz: float
    plan: DecimationPlan
    output_every: int
    lag_steps: int | None          # None: offline smoother; 0: causal filter
    low_snr_ratio: float           # |a| < ratio * sigma -> LOW_SNR
    meta: dict

    @property
    def fs_est_hz(self) -> float:
        return self.plan.fs_out_hz

    @property
    def q(self) -> float:
        return bw.process_noise(self.bandwidth_hz, self.fs_est_hz)

    @cached_property
    def coefficients(self) -> np.ndarray:
        """(K, S): order k's line is sum_s coefficients[k, s] * Psi_s (order_spec.py).
        Computed once (Fractions to floats: ~0.3 ms, several times per streamed block);
        read-only, the setup is immutable."""
        c = coefficient_matrix(self.orders, self.shafts)
        c.flags.writeable = False
        return c

    def combine(self, per_shaft: np.ndarray) -> np.ndarray:
        """(n, S) shaft angles, speeds or accelerations -> (n, K) of each order's line.
        Term by term, so a one-shaft order's value is its shaft's times n exactly."""
        c = self.coefficients
        out = per_shaft[:, 0:1] * c[:, 0]
        for i in range(1, c.shape[1]):
            out = out + per_shaft[:, i:i + 1] * c[:, i]
        return out

    @property
    def lag_s(self) -> float:
        if self.lag_steps is None:
            return math.inf
        return self.lag_steps / self.fs_est_hz

    @property
    def max_latency_s(self) -> float:
        if self.lag_steps is None:
            return math.inf
        steps = max(0, 2 * self.lag_steps - 1)
        return steps / self.fs_est_hz + self.plan.delay / self.fs_hz

    @property
    def method(self) -> str:
        if self.lag_steps is None:
            return "kalman-smoother"
        return "kalman-filter" if self.lag_steps == 0 else "kalman-fixed-lag"


def fitting_passband(bandwidth_hz: float) -> float:
    """Narrowest anti-alias passband whose estimation rate (>= 3 x passband, decimation.py)
    keeps the bandwidth below 2 % of it (1 % spare for the integer decimation factor)."""
    return 1.01 * bandwidth_hz / (bw.MAX_BANDWIDTH_FRACTION * OVERSAMPLING)


def choose_bandwidth(fs_hz: float, bandwidth_hz: float | None,
                     sweep_rate_hz_per_s: float | None, record_s: float | None,
                     passband_hz: float, widen_passband: bool) -> tuple[float, str, float]:
    """(bandwidth, how it was chosen, passband).

    Given: used as is.  Otherwise automatic from the sweep rate and the record length
    (bandwidth.auto_bandwidth), or the streaming default.  With `widen_passband` (the
    passband was not given) the passband is widened until the bandwidth fits the
    estimation rate, so an automatic bandwidth is never refused; one that still does
    not fit (the estimation rate is already the sample rate) is capped and says so.
    A given bandwidth that cannot fit is an error naming the allowed range."""
    if bandwidth_hz is not None:
        bandwidth, source = float(bandwidth_hz), "given"
    elif sweep_rate_hz_per_s is not None:
        bandwidth = bw.auto_bandwidth(sweep_rate_hz_per_s, record_s)
        source = bw.auto_bandwidth_source(sweep_rate_hz_per_s, record_s)
    else:
        bandwidth, source = bw.DEFAULT_STREAM_BANDWIDTH_HZ, "streaming default"
    if widen_passband:
        passband_hz = max(passband_hz, fitting_passband(bandwidth))
    fs_est = plan_decimation(fs_hz, passband_hz).fs_out_hz
    b_max = bw.MAX_BANDWIDTH_FRACTION * fs_est
    if not bandwidth < b_max:
        if source == "given":
            why = (f"the estimation rate is at most the sample rate {fs_hz:g} Hz"
                   if widen_passband else "raise max_order_hz to estimate faster")
            raise validation.fail("bandwidth_hz", bandwidth,
                                  f"must be > 0 and < {b_max:.4g} Hz "
                                  f"({bw.MAX_BANDWIDTH_FRACTION:g} x the estimation rate "
                                  f"{fs_est:.6g} Hz; {why})")
        bandwidth = 0.999 * b_max
        source += f"; capped at {bw.MAX_BANDWIDTH_FRACTION:g} x the estimation rate"
    return bandwidth, source, passband_hz


def make_setup(fs_hz: Any, orders: Any, channel_names: tuple[str, ...], unit: Any,
               bandwidth_hz: float | None, sweep_rate_hz_per_s: float | None,
               passband_hz: float, output_rate_hz: Any, lag_s: Any,
               low_snr_phase_deg: Any, offline: bool, *, record_s: float | None = None,
               widen_passband: bool = False) -> TrackerSetup:
    fs = inputs.positive("fs", fs_hz, "Hz")
    orders = parse_orders(orders)
    unit = inputs.string("unit", unit)
    bandwidth, source, passband_hz = choose_bandwidth(
        fs, bandwidth_hz, sweep_rate_hz_per_s, record_s, passband_hz, widen_passband)
    plan = plan_decimation(fs, passband_hz)
    fs_est = plan.fs_out_hz
    if output_rate_hz is None:
        every = 1
    else:
        rate_out = inputs.positive("output_rate_hz", output_rate_hz, "Hz")
        every = max(1, int(round(fs_est / rate_out)))
    if offline:
        lag_steps = None
    elif lag_s is None:
        lag_steps = int(math.ceil(bw.settling_time(bandwidth) * fs_est))
    else:
        lag = inputs.non_negative("lag_s", lag_s, "s")
        lag_steps = int(math.ceil(lag * fs_est))
    phase = inputs.number_in("low_snr_phase_deg", low_snr_phase_deg, 0.0, 90.0, "deg")
    meta = {"decimation_factor": plan.factor, "fir_taps": len(plan.taps),
            "fir_delay_s": plan.delay / fs, "passband_hz": plan.passband_hz,
            "settling_s": bw.settling_time(bandwidth),
            "close_threshold_hz": bw.CLOSE_BANDWIDTHS * bandwidth,
            "bandwidth_source": source, "low_snr_phase_deg": phase}
    return TrackerSetup(fs, orders, shafts_of(orders), channel_names, unit, float(bandwidth),
                        plan, every, lag_steps, 1.0 / math.radians(phase), meta)


class _TrackerCore:
    """Decimator + Kalman estimator + output scheduling + flags, for one stream."""

    def __init__(self, setup: TrackerSetup):
        self.setup = setup
        n_ch, n_sh = len(setup.channel_names), len(setup.shafts)
        self.dec = StreamingDecimator(setup.plan, n_ch, n_sh)
        alpha = 1.0 / max(1.0, bw.settling_time(setup.bandwidth_hz) * setup.fs_est_hz)
        slope = DIFFUSE_PRIOR * (setup.bandwidth_hz / setup.fs_est_hz) ** 2
        self.est = KalmanOrderEstimator(len(setup.orders), n_ch, setup.q, setup.output_every,
                                        alpha, slope)
        self.noise_gain = bw.noise_gain(setup.bandwidth_hz, setup.fs_est_hz)
        self.min_order_hz = bw.min_order_frequency(setup.bandwidth_hz)
        self.t_origin: float | None = None
        self.run_after_gap = False
        self._next_segment: int | None = None
        self._coincident_runs: np.ndarray | None = None    # open coincidence runs (streaming)
        self._empty: OrderTrackResult | None = None
        self._empty = self.result([])

    # -- time of a global input sample index --------------------------------------------
    def time_of_sample(self, sample: Any) -> Any:
        assert self.t_origin is not None, "no sample has been taken yet"
        return self.t_origin + np.asarray(sample) / self.setup.fs_hz

    def time_of_step(self, step: int) -> float:
        p = self.setup.plan
        return float(self.time_of_sample(step * p.factor + p.delay))

    # -- streaming -----------------------------------------------------------------------
    def feed(self, signals: np.ndarray, angles: np.ndarray) -> list[dict]:
        blk = self.dec.push(signals, angles)
        if len(blk) == 0:
            return []
        freq = self.order_frequencies(blk.speeds)
        theta = self.carriers(blk.angles, freq)
        line = np.abs(freq)
        active = line >= self.min_order_hz
        merge, self._coincident_runs = merge_map(
            line, self.setup.bandwidth_hz, self.setup.fs_est_hz, self.min_order_hz,
            self._coincident_runs, causal=self.setup.lag_steps is not None)
        active &= merge < 0
        self.est.forward(blk.step, theta, blk.signals, blk.speeds, blk.accels, blk.sample,
                         active, carriers=theta, merge=merge)
        return self._emit_ready()

    def order_frequencies(self, speeds: np.ndarray) -> np.ndarray:
        """Signed order frequency a Omega_LP + b Omega_HP (Hz), (n, K), from shaft
        speeds (n, S) in rad/s."""
        return self.setup.combine(speeds) / (2.0 * math.pi)

    @staticmethod
    def forward_sign(freq: np.ndarray) -> np.ndarray:
        """+1, or -1 where the order's carrier turns backward (order_spec.py)."""
        return np.where(freq < 0.0, -1.0, 1.0)

    def carriers(self, angles: np.ndarray, freq: np.ndarray) -> np.ndarray:
        """Forward-turning carrier phases sign(f) (a Psi_LP + b Psi_HP), (n, K)."""
        return self.setup.combine(angles) * self.forward_sign(freq)

    def _emit_ready(self) -> list[dict]:
        lag, est = self.setup.lag_steps, self.est
        if lag is None or est.first_step is None:
            return []
        if lag == 0:
            chunk = self._chunk(slice(0, est.outs.size), est.outs["xf"], None)
            est.discard_before(est.stored_end)
            return [chunk]
        if self._next_segment is None:
            self._next_segment = est.first_step // lag
        chunks = []
        while est.stored_end >= (self._next_segment + 2) * lag:
            m = self._next_segment
            est.smooth((m + 2) * lag)
            chunks.append(self._chunk(est.output_rows(m * lag, (m + 1) * lag),
                                      est.outs["xs"], None))
            est.discard_before((m + 1) * lag)
            self._next_segment = m + 1
        return chunks

    def end_run(self, reason: str) -> list[dict]:
        """Finish the current run ('end' of data or a 'gap'): smooth what is left."""
        est = self.est
        chunks: list[dict] = []
        if est.first_step is not None and self.setup.lag_steps != 0 and est.outs.size:
            est.smooth(est.stored_end)
            chunks.append(self._chunk(slice(0, est.outs.size), est.outs["xs"], reason))
        est.reset()
        self._next_segment = None
        self._coincident_runs = None
        self.run_after_gap = False
        return chunks

    def gap(self, n_missing: int) -> None:
        self.dec.skip(n_missing)
        self.run_after_gap = True

    # -- output assembly -------------------------------------------------------------------
    def _chunk(self, rows: slice, states: np.ndarray, end_reason: str | None) -> dict:
        est, outs = self.est, self.est.outs
        x = states[rows]
        amp = x[:, 0::2, :] + 1j * x[:, 1::2, :]
        last_step = est.stored_end - 1 if end_reason else None
        steps = outs["step"][rows].copy()
        # how much data each order's estimate rests on since / until its state was
        # reset (standstill); the smoother also sees the resets after it
        support = {"steps": steps, "since": steps[:, None] - outs["restart"][rows]}
        if self.setup.lag_steps != 0:
            support["until"] = est.next_resets(steps) - steps[:, None]
        return self.assemble(outs["sample"][rows].copy(),
                             amp.copy(),
                             outs["speed"][rows, :len(self.setup.shafts)].copy(),
                             outs["accel"][rows, :len(self.setup.shafts)].copy(),
                             outs["nv"][rows].copy(),
                             est.first_step, last_step, end_reason, support,
                             outs["carrier"][rows].copy(), outs["merge"][rows].copy())

    def assemble(self, samples, amp, speeds, accels, noise_var, first_step, last_step,
                 end_reason, support: dict | None = None, carriers=None, merge=None) -> dict:
        s = self.setup
        times = self.time_of_sample(samples).astype(float)
        sigma = np.sqrt(2.0 * self.noise_gain * noise_var)[:, None, :] \
            * np.ones((1, len(s.orders), 1))
        freq = self.order_frequencies(speeds)
        quality = np.zeros(amp.shape, dtype=np.uint8)
        close = bw.orders_too_close(freq, self.order_frequencies(accels), s.bandwidth_hz)
        quality[close] |= np.uint8(Quality.ORDERS_TOO_CLOSE)
        low = (np.abs(amp) < s.low_snr_ratio * sigma) \
            | (np.abs(freq) > s.plan.passband_hz)[:, :, None]
        quality[low] |= np.uint8(Quality.LOW_SNR)
        settle = bw.settling_time(s.bandwidth_hz)
        start = self.time_of_step(first_step)
        early = times - start < settle
        quality[early] |= np.uint8(Quality.SETTLING | (Quality.DROPPED_INPUT
                                                       if self.run_after_gap else 0))
        if end_reason is not None:
            late = self.time_of_step(last_step) - times < settle
            quality[late] |= np.uint8(Quality.SETTLING if end_reason == "end"
                                      else Quality.DROPPED_INPUT)
        # An order without a usable frequency (standstill) has no estimate: 0, LOW_SNR.
        # Within one settling time of such a stretch its estimate lacks support: SETTLING.
        inactive = np.abs(freq) < self.min_order_hz
        amp = np.where(inactive[:, :, None], 0.0, amp)
        quality[inactive] |= np.uint8(Quality.LOW_SNR)
        if support is not None:
            settle_steps = settle * s.fs_est_hz
            since = support["since"]
            fresh = (support["steps"][:, None] - since > first_step) & (since < settle_steps)
            if "until" in support:
                fresh |= support["until"] < settle_steps
            quality[fresh] |= np.uint8(Quality.SETTLING)
        if merge is None:
            merge = np.full(freq.shape, -1, dtype=np.int64)
        elif (merge >= 0).any():
            # a coincident order is its representative's line against its own carrier
            # (coincidence.py); representatives come first, so one pass resolves chains
            for k in range(len(s.orders)):
                rows = np.flatnonzero(merge[:, k] >= 0)
                if not len(rows):
                    continue
                rep = merge[rows, k]
                turn = np.exp(1j * (carriers[rows, rep] - carriers[rows, k]))
                amp[rows, k, :] = amp[rows, rep, :] * turn[:, None]
                sigma[rows, k, :] = sigma[rows, rep, :]
                quality[rows, k, :] = quality[rows, rep, :] | np.uint8(Quality.ORDERS_TOO_CLOSE)
        return {"times": times, "amplitude": amp, "quality": quality, "sigma": sigma,
                "speeds": speeds, "coincident_with": merge.astype(np.int8)}

    def result(self, chunks: list[dict]) -> OrderTrackResult:
        if not chunks and self._empty is not None:
            return self._empty               # immutable and shared: nothing to copy
        s = self.setup
        k, c, n_sh = len(s.orders), len(s.channel_names), len(s.shafts)
        if chunks:
            cat = np.concatenate
            times = cat([ch["times"] for ch in chunks])
            amp = cat([ch["amplitude"] for ch in chunks])
            quality = cat([ch["quality"] for ch in chunks])
            sigma = cat([ch["sigma"] for ch in chunks])
            speeds = cat([ch["speeds"] for ch in chunks])
            coincident = cat([ch["coincident_with"] for ch in chunks])
        else:
            times, speeds = np.zeros(0), np.zeros((0, n_sh))
            amp = np.zeros((0, k, c), complex)
            quality = np.zeros((0, k, c), np.uint8)
            sigma = np.zeros((0, k, c))
            coincident = np.zeros((0, k), np.int8)
        return OrderTrackResult(
            times=times, orders=s.orders, channel_names=s.channel_names, unit=s.unit,
            shaft_speed_rad_s={sh: speeds[:, i] for i, sh in enumerate(s.shafts)},
            amplitude=amp, quality=quality, amplitude_sigma=sigma,
            bandwidth_hz=s.bandwidth_hz, lag_s=s.lag_s, fs_estimation_hz=s.fs_est_hz,
            method=s.method, meta=dict(s.meta), coincident_with=coincident)


# ------------------------------------------------------------------------------------------
def record_order_frequencies(angles: np.ndarray, shafts, orders, fs: float):
    """Order frequencies on a ~1 kHz grid, for the automatic passband and bandwidth."""
    stride = max(1, int(round(fs / 1000.0)))
    coarse = angles[::stride]
    dt = stride / fs
    if len(coarse) < 2:
        return np.zeros((1, len(orders))), dt
    omega = np.gradient(coarse, dt, axis=0)
    return omega @ coefficient_matrix(orders, shafts).T / (2.0 * math.pi), dt


def record_passband(order_freq_hz: np.ndarray) -> float:
    """Offline passband before fitting the bandwidth: 1.1 x the highest order frequency
    of the record, at least 50 Hz."""
    return max(MIN_PASSBAND_HZ, PASSBAND_MARGIN * float(np.max(np.abs(order_freq_hz))))


def track_orders(signals: Any, angles: Any, fs: Any, orders: Any = None,
                 bandwidth_hz: Any = None, *, channel_names: Any = None, unit: str = "um",
                 t0: Any = 0.0, output_rate_hz: Any = DEFAULT_OUTPUT_RATE_HZ,
                 max_order_hz: Any = None, method: str = "kalman",
                 low_snr_phase_deg: Any = DEFAULT_LOW_SNR_PHASE_DEG) -> OrderTrackResult:
    """Offline joint order tracking of a whole record (zero-phase smoother).

    signals: (n, C) array, (n,) array or mapping channel -> (n,) array (probe
    unit, e.g. um).  angles: mapping shaft ('lp'/'hp') -> (n,) unwrapped angle
    (rad) at the same samples.  fs: sample rate (Hz).  orders: list like
    ['1xLP', '1xHP', '2xLP', '2xHP'] (default).  bandwidth_hz: envelope -3 dB
    bandwidth; None picks max(0.5 Hz, sqrt(max sweep rate), 4 / record length)
    (bandwidth.py); without max_order_hz the passband widens until it fits.
    method 'kalman' (adjoint RTS smoother, O(n)) or 'ls' (global Vold-Kalman least squares,
    banded solve; more memory).  Estimates are returned every 1/output_rate_hz
    (None: every decimated sample).
    """
    fs_v = inputs.positive("fs", fs, "Hz")
    if method not in METHODS:
        raise RigError(f"method = {method!r}: must be one of {', '.join(METHODS)}")
    order_list = parse_orders(orders)
    bandwidth = inputs.optional_positive("bandwidth_hz", bandwidth_hz, "Hz")
    max_order = inputs.optional_positive("max_order_hz", max_order_hz, "Hz")
    t_start = inputs.finite("t0", t0, "s")
    names = None if channel_names is None else inputs.channel_names(channel_names)
    sig, names = inputs.signal_matrix(signals, names)
    shafts = shafts_of(order_list)
    ang = inputs.angle_matrix(angles, shafts, sig.shape[0], fs_v)
    freq, dt = record_order_frequencies(ang, shafts, order_list, fs_v)
    passband = max_order if max_order is not None else record_passband(freq)
    sweep = bw.max_sweep_rate(freq, dt)
    setup = make_setup(fs_v, order_list, names, unit, bandwidth, sweep, passband,
                       output_rate_hz, None, low_snr_phase_deg, offline=True,
                       record_s=sig.shape[0] / fs_v, widen_passband=max_order is None)
    core = _TrackerCore(setup)
    core.t_origin = t_start
    if method == "kalman":
        chunks = core.feed(sig, ang) + core.end_run("end")
    else:
        chunks = _track_ls(core, sig, ang)
    if not chunks or not len(chunks[0]["times"]):
        need = 2 * setup.plan.delay + setup.plan.factor * setup.output_every
        raise RigError(f"signals = <{sig.shape[0]} samples>: record too short; need more than "
                       f"{need} samples (anti-alias FIR and one output interval)")
    result = core.result(chunks)
    result.meta["sweep_rate_hz_per_s"] = sweep
    return result


def _track_ls(core: _TrackerCore, sig: np.ndarray, ang: np.ndarray) -> list[dict]:
    from rig_nodes.analysis.vold_kalman_ls import vold_kalman_ls
    s = core.setup
    blk = core.dec.push(sig, ang)
    if len(blk) == 0:
        return []
    freq = core.order_frequencies(blk.speeds)
    theta = core.carriers(blk.angles, freq)
    merge, _ = merge_map(np.abs(freq), s.bandwidth_hz, s.fs_est_hz, core.min_order_hz,
                         causal=False)
    if (merge >= 0).any():
        raise RigError("method = 'ls': coincident orders (coincidence.py) are handled by the "
                       "'kalman' method only")
    amp = vold_kalman_ls(blk.signals, theta, s.q)
    fit = np.einsum("tkc,tk->tc", amp, np.exp(1j * theta)).real
    noise_var = np.var(blk.signals - fit, axis=0)[None, :] * np.ones((len(blk), 1))
    out = blk.step % s.output_every == 0
    return [core.assemble(blk.sample[out], amp[out], blk.speeds[out], blk.accels[out],
                          noise_var[out],
                          int(blk.step[0]), int(blk.step[-1]), "end")]


class StreamingOrderTracker:
    """Block-by-block joint order tracker (fixed-lag smoother or causal filter).

    ``process(samples (n, C), angles {'lp': (n,), 'hp': (n,)}, t0)`` consumes the
    next block, whose first sample is at time t0 (s), and returns the estimates
    that became final (an `OrderTrackResult`, possibly empty) with the times they
    refer to.  Estimate times are the first block's t0 plus sample count / fs;
    later t0 values only detect gaps (tolerance half a sample).  A block starting
    later than the previous one ended opens a gap: the run before it is closed
    (its last settling time flagged DROPPED_INPUT) and the estimator restarts
    after it; an earlier t0 is refused.  ``flush()`` ends the stream.

    lag_s: None -> one settling time 1/B (the smoother's impulse response has
    decayed to 0.4 %); 0 -> causal Kalman filter.  bandwidth_hz: None -> from
    `sweep_rate_hz_per_s` by the sqrt rule, else 2 Hz.  max_order_hz: highest
    order frequency to pass (default: the top harmonic at 12 000 r/min); orders
    above it are flagged LOW_SNR.  batch_s: input is processed in batches of at
    least this much (default 50 ms, 0 for the causal filter) to amortise the
    per-call cost; it adds to `max_latency_s`, not to the values.
    """

    def __init__(self, channel_names: Any, fs: Any, orders: Any = None,
                 bandwidth_hz: Any = None, lag_s: Any = None, *, unit: str = "um",
                 output_rate_hz: Any = DEFAULT_OUTPUT_RATE_HZ, max_order_hz: Any = None,
                 sweep_rate_hz_per_s: Any = None,
                 low_snr_phase_deg: Any = DEFAULT_LOW_SNR_PHASE_DEG, batch_s: Any = None):
        names = inputs.channel_names(channel_names)
        fs_v = inputs.positive("fs", fs, "Hz")
        order_list = parse_orders(orders)
        bandwidth = inputs.optional_positive("bandwidth_hz", bandwidth_hz, "Hz")
        sweep = None if sweep_rate_hz_per_s is None else \
            inputs.non_negative("sweep_rate_hz_per_s", sweep_rate_hz_per_s, "Hz/s")
        if max_order_hz is None:
            top = max(o.max_multiple for o in order_list)
            passband = top * DEFAULT_MAX_SHAFT_RPM / 60.0
        else:
            passband = inputs.positive("max_order_hz", max_order_hz, "Hz")
        self.setup = make_setup(fs_v, order_list, names, unit, bandwidth, sweep, passband,
                                output_rate_hz, lag_s, low_snr_phase_deg, offline=False,
                                widen_passband=max_order_hz is None)
        self._core = _TrackerCore(self.setup)
        # ORDERS_TOO_CLOSE from the close-order error bound of the estimates so far
        # (error_bound.py), as `rig analyze` flags it from the whole record
        self._bound = CausalCloseOrderBound(len(self.setup.orders), len(names),
                                            self.setup.bandwidth_hz)
        self._last_angles: np.ndarray | None = None
        # Small blocks are collected and run through the pipeline together: the
        # per-call cost of the numba kernels is paid once per batch.  Outputs hang
        # on global sample indices, so batching changes when estimates come out,
        # never their values.  The fixed-lag smoother emits per segment (lag_s)
        # anyway; the causal filter does not batch unless asked to.
        if batch_s is None:
            batch_s = 0.0 if self.setup.lag_steps == 0 else DEFAULT_BATCH_S
        batch = inputs.non_negative("batch_s", batch_s, "s")
        self._batch_samples = max(1, int(round(batch * fs_v)))
        self._pending: list[tuple[np.ndarray, np.ndarray]] = []
        self._pending_n = 0

    # -- what callers need to know -----------------------------------------------------------
    @property
    def lag_s(self) -> float:
        return self.setup.lag_s

    @property
    def max_latency_s(self) -> float:
        """Longest time between an estimate's time and the process() call returning it."""
        return self.setup.max_latency_s + (self._batch_samples - 1) / self.setup.fs_hz

    @property
    def bandwidth_hz(self) -> float:
        return self.setup.bandwidth_hz

    @property
    def orders(self) -> tuple[Order, ...]:
        return self.setup.orders

    @property
    def channel_names(self) -> tuple[str, ...]:
        return self.setup.channel_names

    @property
    def next_t0(self) -> float | None:
        """Time the next contiguous block is expected to start at (None before the first)."""
        core = self._core
        return None if core.t_origin is None else \
            float(core.time_of_sample(core.dec.next_sample + self._pending_n))

    # -- data ----------------------------------------------------------------------------------
    def process(self, samples: Any, angles: Any, t0: Any) -> OrderTrackResult:
        s, core = self.setup, self._core
        sig, _ = inputs.signal_matrix(samples, s.channel_names, "samples", names_checked=True)
        ang = inputs.angle_matrix(angles, s.shafts, sig.shape[0], s.fs_hz)
        t_first = inputs.finite("t0", t0, "s")
        chunks: list[dict] = []
        if core.t_origin is None:
            core.t_origin = t_first
        else:
            expected = self.next_t0
            assert expected is not None             # t_origin is set
            offset = (t_first - expected) * s.fs_hz
            if offset < -0.5:
                raise RigError(f"t0 = {t_first!r}: overlaps the previous block, which ended "
                               f"before {expected!r} s; blocks must be contiguous or later "
                               "(a later t0 is bridged as DROPPED_INPUT)")
            if offset > 0.5:
                chunks += self._run_pending()
                chunks += core.end_run("gap")
                core.gap(int(round(offset)))
                self._last_angles = None
        if self._last_angles is not None:
            step = np.abs(ang[0] - self._last_angles)
            if np.any(step >= math.pi):
                i = int(np.argmax(step))
                raise RigError(f"angles[{s.shafts[i]!r}][0] = {ang[0, i]!r}: jumps by "
                               f"{step[i]:.4g} rad from the previous block's last angle; "
                               "angles must stay unwrapped across blocks")
        self._last_angles = ang[-1].copy()
        # copy: the caller may reuse its buffer before the batch runs
        self._pending.append((sig.copy(), ang))
        self._pending_n += len(sig)
        if self._pending_n >= self._batch_samples:
            chunks += self._run_pending()
        return self._bound.update(core.result(chunks))

    def _run_pending(self) -> list[dict]:
        if not self._pending:
            return []
        if len(self._pending) == 1:
            sig, ang = self._pending[0]
        else:
            sig = np.concatenate([p[0] for p in self._pending])
            ang = np.concatenate([p[1] for p in self._pending])
        self._pending, self._pending_n = [], 0
        return self._core.feed(sig, ang)

    def flush(self) -> OrderTrackResult:
        """End of stream: smooth and return everything still pending."""
        core = self._core
        chunks = self._run_pending() + core.end_run("end")
        core.dec.skip(0)          # a later block starts a fresh run
        self._last_angles = None
        out = self._bound.update(core.result(chunks))
        self._bound.reset()
        return out
