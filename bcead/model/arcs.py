"""Carrier-phase arcs: loss of lock, data gaps and a code-minus-phase jump test.

Per satellite, over the rows that have both code and phase, in time order, a new arc starts at

- the first observation of the satellite,
- a loss-of-lock indicator with bit 0 set (LLI odd), or an epoch flag 1 (power failure) or 6,
- a gap since the satellite's previous observation longer than ``max_gap_s``,
- a jump of the code-minus-phase bias ``b = P - L``: ``(b - mean)^2 >= (k sigma)^2``, with the
  running mean and variance of ``b`` since the arc's start over at most ``window`` samples
  (after a reset: mean ``b``, variance ``init_sigma_m^2``).

These are the rules of the authors' single-frequency detector (GPSTk OneFreqCSDetector,
[BCE] examples/rnx_2_gtsam.cpp) with their settings as defaults (5.5 sigma, 1500 samples,
4 m), written here from that description. The running statistics are linear recursions between
resets, so each stretch is evaluated with cumulative sums and a first-order filter; Python only
loops over detected resets and blocks of samples.

``unstable_period_s`` optionally deletes the observations of the slip epoch and the following
seconds (the authors' SatArcMarker used 31 s; not the default here because it removes data).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.signal import lfilter

from bcead.model.settings import ArcSettings

__all__ = ["ArcResult", "ArcSettings", "assign_arcs", "detect_jumps"]

_BLOCK = 4096
_FLAG_EPOCHS = (1, 6)


@dataclass(frozen=True)
class ArcResult:
    """Arc id (-1 without phase), slip flag and keep mask, aligned with the input rows."""

    arc: np.ndarray
    slip: np.ndarray
    keep: np.ndarray


def assign_arcs(t: np.ndarray, sat: np.ndarray, code: np.ndarray, phase: np.ndarray,
                lli: np.ndarray, epoch_flag: np.ndarray | None = None,
                settings: ArcSettings | None = None, interval: float | None = None
                ) -> ArcResult:
    """Carrier-phase arcs of observation rows (any order).

    Parameters
    ----------
    t : array (N,)
        Time, s (continuous).
    sat : array of str (N,)
        Satellite ids.
    code, phase : array (N,)
        Pseudorange and carrier phase, m (NaN where absent).
    lli : array (N,)
        Loss-of-lock indicators of the phase (0 if blank).
    epoch_flag : array (N,), optional
        RINEX epoch flags.
    settings : ArcSettings, optional
    interval : float, optional
        Observation interval, s (estimated from ``t`` when None).

    Returns
    -------
    ArcResult
        Global arc ids numbered by satellite then time.
    """
    settings = settings or ArcSettings()
    t = np.asarray(t, dtype=float)
    n = len(t)
    arc = np.full(n, -1, np.int64)
    slip = np.zeros(n, bool)
    keep = np.ones(n, bool)
    has = np.isfinite(code) & np.isfinite(phase)
    if not has.any():
        return ArcResult(arc, slip, keep)
    max_gap = settings.max_gap_s
    if max_gap is None:
        max_gap = 1.1 * (interval if interval else _interval(t))
    rows = np.flatnonzero(has)
    sat_codes = pd.factorize(np.asarray(sat, dtype=object)[rows], sort=True)[0]
    order = rows[np.lexsort((t[rows], sat_codes))]
    sat_sorted = sat_codes[np.lexsort((t[rows], sat_codes))]
    starts = np.r_[0, np.flatnonzero(np.diff(sat_sorted)) + 1, len(order)]
    flags = np.zeros(n, int) if epoch_flag is None else np.asarray(epoch_flag)
    lli = np.nan_to_num(np.asarray(lli, dtype=float)).astype(np.int64)
    next_arc = 0
    for lo, hi in itertools.pairwise(starts):
        idx = order[lo:hi]
        ts = t[idx]
        forced = np.zeros(len(idx), bool)
        forced[0] = True
        forced[1:] |= np.diff(ts) > max_gap
        forced |= (lli[idx] & 1).astype(bool) | np.isin(flags[idx], _FLAG_EPOCHS)
        jumps = detect_jumps(code[idx] - phase[idx], forced, settings)
        arc[idx] = next_arc + np.cumsum(jumps) - 1
        next_arc = int(arc[idx][-1]) + 1
        slip[idx] = jumps
        if settings.unstable_period_s > 0:
            keep[idx] = ~_unstable(ts, jumps, settings.unstable_period_s)
    return ArcResult(arc, slip, keep)


def _interval(t: np.ndarray) -> float:
    steps = np.diff(np.unique(t))
    return float(np.median(steps)) if len(steps) else 1.0


def _unstable(t: np.ndarray, jumps: np.ndarray, period: float) -> np.ndarray:
    """Samples within ``period`` s after a slip (not the first sighting) of one satellite."""
    slip_times = t[np.flatnonzero(jumps)[1:]]
    if len(slip_times) == 0:
        return np.zeros(len(t), bool)
    last = np.searchsorted(slip_times, t, side="right") - 1
    since = t - slip_times[np.maximum(last, 0)]
    return (last >= 0) & (since <= period)


def detect_jumps(bias: np.ndarray, forced: np.ndarray, settings: ArcSettings) -> np.ndarray:
    """Reset flags of one satellite's code-minus-phase series (``forced`` resets included).

    Parameters
    ----------
    bias : array (n,)
        Code minus phase, m, in time order.
    forced : array of bool (n,)
        Resets known beforehand (first sample, gaps, loss of lock).
    settings : ArcSettings
    """
    bias = np.asarray(bias, dtype=float)
    resets = np.asarray(forced, dtype=bool).copy()
    resets[0] = True
    forced_at = np.flatnonzero(resets)
    k2 = settings.threshold_sigma**2
    window = settings.window
    pos, n = 0, len(bias)
    mean = var = 0.0
    count = 0
    while pos < n:
        if resets[pos]:
            mean, var, count = bias[pos], settings.init_sigma_m**2, 1
            pos += 1
            continue
        nxt = forced_at[np.searchsorted(forced_at, pos)] if forced_at[-1] >= pos else n
        end = min(nxt, pos + _BLOCK)
        means, variances, counts = _running(bias[pos:end], mean, var, count, window)
        prev_mean = np.r_[mean, means[:-1]]
        prev_var = np.r_[var, variances[:-1]]
        jump = (bias[pos:end] - prev_mean) ** 2 >= k2 * prev_var
        if jump.any():
            first = int(np.argmax(jump))
            resets[pos + first] = True
            forced_at = np.flatnonzero(resets)
            pos += first
            continue
        mean, var, count = means[-1], variances[-1], counts[-1]
        pos = end
    return resets


def _running(x: np.ndarray, mean0: float, var0: float, count0: int, window: int
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Running mean/variance after each sample, from the state before the first one.

    ``m_i = m_{i-1} + (x_i - m_{i-1}) / c_i`` and ``v_i = v_{i-1} + (d_i - v_{i-1}) / c_i``
    with ``d_i = (x_i - m_{i-1})^2`` and ``c_i = min(c_0 + i + 1, window)``.
    """
    n = len(x)
    counts = np.minimum(count0 + np.arange(1, n + 1), window)
    growing = int(np.clip(window - count0, 0, n))
    y = x - mean0                                     # work relative to the start for precision
    means = np.empty(n)
    variances = np.empty(n)
    if growing:
        c = counts[:growing].astype(float)
        means[:growing] = np.cumsum(y[:growing]) / c  # (c0 * 0 + sum) / c, relative mean
        prev = np.r_[0.0, means[:growing - 1]]
        d = (y[:growing] - prev) ** 2
        variances[:growing] = (count0 * var0 + np.cumsum(d)) / c
    if growing < n:
        a = 1.0 - 1.0 / window
        m_start = means[growing - 1] if growing else 0.0
        v_start = variances[growing - 1] if growing else var0
        rest = y[growing:]
        means[growing:] = lfilter([1.0 / window], [1.0, -a], rest, zi=[a * m_start])[0]
        prev = np.r_[m_start, means[growing:-1]]
        d = (rest - prev) ** 2
        variances[growing:] = lfilter([1.0 / window], [1.0, -a], d, zi=[a * v_start])[0]
    return means + mean0, variances, counts
