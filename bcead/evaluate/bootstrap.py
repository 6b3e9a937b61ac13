"""Moving-block bootstrap of per-epoch errors: confidence intervals, paired differences, best sets.

The horizontal errors of one run are a time series: consecutive epochs share satellites,
multipath and the estimator's state, so they are strongly autocorrelated and an i.i.d. bootstrap
would understate every interval. The moving-block bootstrap (Kuensch, Ann. Stat. 1989) resamples
blocks of ``b`` consecutive epochs instead: a resample is ``ceil(n / b)`` blocks whose starts are
drawn uniformly from ``0 .. n - b``, concatenated and cut to ``n`` epochs.

Block length (:func:`optimal_block_length`, :func:`block_length`): the automatic rule of Politis
and White (Econometric Reviews 2004) with the correction of Patton, Politis and White
(Econometric Reviews 2009). It estimates the spectral quantities ``G = sum_k |k| R(k)`` and
``g(0) = sum_k R(k)`` of the series with the flat-top lag window of Politis and Romano (1995),
its bandwidth ``M = 2 m`` where ``m`` is the smallest lag after which ``K_N = max(5, log10 n)``
consecutive autocorrelations are insignificant (below ``2 sqrt(log10(n) / n)``), ``M`` at most
``sqrt(n) + K_N``; then ``b = (2 G^2 / D)^(1/3) n^(1/3)`` with ``D = 4/3 g(0)^2`` (the
circular-block value, which the 2009 correction shows is also the moving-block one), at most
``min(3 sqrt(n), n / 3)``. The rule minimises the mean squared error of the block bootstrap's
variance of the sample MEAN; for the median, RMSE and 95th percentile here it is the standard
practical choice, not an optimum. One block length serves every run of a dataset (so that the
resamples are paired): the LARGEST of the runs' rule values, rounded up - too short a block
understates the dependence, and with it the width of every interval.

Intervals: percentile intervals of ``resamples`` resamples at ``level`` (95 %), from a fixed seed
(:func:`numpy.random.default_rng`): the same errors give the same bytes. Differences between two
runs are computed on the SAME resampled epochs (the epochs are matched across the runs), so their
interval is the paired one. The best set of a statistic (:func:`best_sets`) is the run with the
lowest value and every run whose difference to it has an interval containing 0: per pair, at the
interval's level, not a family-wise confidence set for the best (that would be Hansen, Lunde and
Nason's model confidence set, Econometrica 2011).

The maximum gets no interval: the bootstrap distribution of a sample maximum is degenerate (no
resample exceeds the observed maximum, and about 63 % of resamples contain it; the bootstrap is
inconsistent for extremes: Bickel and Freedman, Ann. Stat. 1981), so an interval would claim a
precision it does not have. The maximum is reported as a value only, never as resolved; the
95th percentile, which has an interval, is the tail statistic to compare.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from bcead.errors import InputError
from bcead.evaluate.stats import summarize
from bcead.fields import Validated
from bcead.fields import field_ as _f

__all__ = ["CI_STATISTICS", "BootstrapResult", "BootstrapSettings", "best_sets",
           "block_indices", "block_length", "block_starts", "bootstrap_runs", "epoch_counts",
           "optimal_block_length", "paired_epochs"]

CI_STATISTICS = ("median", "variance", "rmse", "p95")
"""Statistics that get an interval (the maximum does not: see the module doc)."""
VALUE_ONLY = ("max",)
"""Statistics reported as a value only."""
CHUNK_ELEMENTS = 2_000_000
"""Epoch counts of the resamples held in memory at once (about 16 MB)."""
SOURCE = "Politis and White 2004; Patton, Politis and White 2009"


@dataclass(frozen=True)
class BootstrapSettings(Validated):
    """The bootstrap of a workflow's summaries (``evaluation.bootstrap`` of the config)."""

    resamples: int = _f(2000, "number of bootstrap resamples (percentile intervals want "
                        "1000 or more)", low=100)
    level: float = _f(0.95, "level of every two-sided percentile interval", low=0.5, high=0.999)
    seed: int = _f(0, "seed of the resampling (numpy default_rng): deterministic tables", low=0)
    block: int | None = _f(None, "block length; null = the Politis-White rule on the runs' "
                           "error series, the largest over the runs", "epochs", SOURCE, low=1)


def optimal_block_length(x: np.ndarray) -> float:
    """The Politis-White / Patton-Politis-White block length of one series (module doc).

    Parameters
    ----------
    x : array_like, shape (n,)
        The series, n >= 3, finite.

    Returns
    -------
    float
        The moving-block (= circular-block) length, in samples, in ``[1, min(3 sqrt(n), n/3)]``
        before rounding (a constant series gives 1).
    """
    x = np.asarray(x, dtype=float).ravel()
    n = x.size
    if n < 3 or not np.all(np.isfinite(x)):
        raise InputError(None, f"a block length needs at least 3 finite values, got {n}")
    b_max = math.ceil(min(3.0 * math.sqrt(n), n / 3.0))
    eps = x - x.mean()
    gamma0 = float(eps @ eps) / n
    if gamma0 == 0.0:
        return 1.0
    k_n = max(5, int(math.log10(n)))
    m_max = math.ceil(math.sqrt(n)) + k_n
    lags = np.arange(0, min(m_max + k_n, n - 1) + 1)
    acv = np.array([float(eps[k:] @ eps[:n - k]) / n for k in lags])
    rho = np.abs(acv / gamma0)
    critical = 2.0 * math.sqrt(math.log10(n) / n)
    m_hat = next((m for m in range(0, len(lags) - k_n)
                  if np.all(rho[m + 1:m + 1 + k_n] < critical)), m_max)
    bandwidth = min(2 * max(m_hat, 1), m_max, len(lags) - 1)
    k = np.arange(1, bandwidth + 1)
    window = np.where(k / bandwidth <= 0.5, 1.0, 2.0 * (1.0 - k / bandwidth))
    g_big = 2.0 * float(np.sum(window * k * acv[k]))
    g_zero = gamma0 + 2.0 * float(np.sum(window * acv[k]))
    if g_zero <= 0.0:
        return float(b_max)
    d_cb = 4.0 / 3.0 * g_zero ** 2
    b = (2.0 * g_big ** 2 / d_cb) ** (1.0 / 3.0) * n ** (1.0 / 3.0)
    return float(min(max(b, 1.0), b_max))


def block_length(series: Sequence[np.ndarray]) -> int:
    """One block length for paired resampling of several runs: the largest rule value of
    :func:`optimal_block_length` over the series, rounded up."""
    values = [optimal_block_length(s) for s in series if np.asarray(s).size >= 3]
    if not values:
        raise InputError(None, "no series with at least 3 values to choose a block length from")
    return math.ceil(max(values) - 1e-9)


def block_starts(n: int, block: int, resamples: int, rng: np.random.Generator) -> np.ndarray:
    """The block starts of ``resamples`` moving-block resamples of ``n`` epochs:
    ``(resamples, ceil(n / block))`` ints, uniform on ``0 .. n - block``."""
    if n < 1 or not 1 <= block <= n:
        raise InputError(None, f"a block length must lie in [1, {n}], got {block}")
    return rng.integers(0, n - block + 1, size=(resamples, -(-n // block)))


def block_indices(n: int, block: int, resamples: int, rng: np.random.Generator) -> np.ndarray:
    """Moving-block resamples of ``0 .. n-1``: an int array ``(resamples, n)`` (the epochs of
    :func:`block_starts`, concatenated and cut to ``n``)."""
    starts = block_starts(n, block, resamples, rng)
    index = (starts[:, :, None] + np.arange(block)[None, None, :]).reshape(resamples, -1)
    return index[:, :n]


def epoch_counts(starts: np.ndarray, n: int, block: int) -> np.ndarray:
    """How often each epoch occurs in each resample of :func:`block_starts`: ``(rows, n)``
    ints, each row summing to ``n`` (the last block is cut to what fills ``n``)."""
    rows, blocks = starts.shape
    lengths = np.full(blocks, block)
    lengths[-1] = n - (blocks - 1) * block
    steps = np.zeros((rows, n + 1), dtype=np.int32)
    row = np.repeat(np.arange(rows), blocks)
    np.add.at(steps, (row, starts.ravel()), 1)
    np.add.at(steps, (row, (starts + lengths).ravel()), -1)
    return np.cumsum(steps[:, :n], axis=1, dtype=np.int32)


def _quantile_rows(values_sorted: np.ndarray, counts_sorted: np.ndarray, q: float) -> np.ndarray:
    """numpy's linear-interpolation quantile ``q`` of every resample, from the sorted values
    and each resample's counts of them (no resample is materialised)."""
    n = values_sorted.size
    h = (n - 1) * q
    j = int(np.floor(h))
    frac = h - j
    cum = np.cumsum(counts_sorted, axis=1, dtype=np.int32)
    low = values_sorted[np.minimum(np.count_nonzero(cum <= j, axis=1), n - 1)]
    if frac == 0.0:
        return low
    high = values_sorted[np.minimum(np.count_nonzero(cum <= j + 1, axis=1), n - 1)]
    return low + frac * (high - low)


QUANTILES = {"median": 0.5, "p95": 0.95}


def _statistics(errors: np.ndarray, counts: np.ndarray, statistics: Sequence[str],
                weights: np.ndarray | None = None) -> np.ndarray:
    """Each statistic of one run on every resample given by its epoch ``counts``
    ``(rows, n)`` (``weights``: the same as floats): ``(rows, len(statistics))``; the formulas
    of :func:`bcead.evaluate.stats.summarize`."""
    n = errors.size
    out = np.empty((counts.shape[0], len(statistics)))
    weights = counts.astype(float) if weights is None else weights
    total = weights @ errors
    squares = weights @ (errors * errors)
    order = np.argsort(errors, kind="stable")
    sorted_counts = counts[:, order] if any(s in QUANTILES for s in statistics) else None
    for j, s in enumerate(statistics):
        if s in QUANTILES:
            out[:, j] = _quantile_rows(errors[order], sorted_counts, QUANTILES[s])
        elif s == "rmse":
            out[:, j] = np.sqrt(squares / n)
        elif s == "mean":
            out[:, j] = total / n
        elif s == "variance":
            out[:, j] = np.maximum(squares - total * total / n, 0.0) / (n - 1)
        else:
            raise InputError(None, f"no bootstrap for the statistic '{s}'")
    return out


def _replicates(series: Mapping[str, np.ndarray], starts: np.ndarray, block: int,
                statistics: Sequence[str]) -> dict[str, np.ndarray]:
    """The statistics of every run on every resample: run -> ``(resamples, len(statistics))``
    (the resamples in chunks of :data:`CHUNK_ELEMENTS` counts)."""
    n = next(iter(series.values())).size
    rows = max(1, CHUNK_ELEMENTS // n)
    parts: dict[str, list[np.ndarray]] = {r: [] for r in series}
    for i in range(0, starts.shape[0], rows):
        counts = epoch_counts(starts[i:i + rows], n, block)
        weights = counts.astype(float)
        for run, errors in series.items():
            parts[run].append(_statistics(errors, counts, statistics, weights))
    return {run: np.concatenate(p, axis=0) for run, p in parts.items()}


def paired_epochs(frames: Mapping[str, pd.DataFrame], *, source: str | None = None
                  ) -> dict[str, np.ndarray]:
    """Horizontal errors of every run on the epochs all runs share, in time order.

    ``frames``: run -> its per-epoch errors (:func:`bcead.evaluate.rsos.epoch_errors`; columns
    ``week, tow, ref_tow, horizontal``). Epochs are matched on ``(week, tow, ref_tow)``
    (millisecond resolution); runs whose epochs differ are compared on the common ones.
    """
    keyed = {}
    for run, frame in frames.items():
        key = pd.MultiIndex.from_arrays([frame["week"].to_numpy("int64"),
                                         np.round(frame["tow"].to_numpy(float) * 1e3),
                                         np.round(frame["ref_tow"].to_numpy(float) * 1e3)])
        if key.has_duplicates:
            raise InputError(source, f"{run}: an epoch pair appears twice in its errors")
        keyed[run] = pd.Series(frame["horizontal"].to_numpy(float), index=key)
    common = None
    for series in keyed.values():
        common = series.index if common is None else common.intersection(series.index)
    if common is None or len(common) == 0:
        raise InputError(source, "the runs share no epoch")
    common = common.sort_values()
    return {run: series.loc[common].to_numpy() for run, series in keyed.items()}


@dataclass(frozen=True)
class BootstrapResult:
    """Point values, intervals, paired differences and best sets of the runs of one dataset.

    ``values``: run x statistic (the run's own epochs, equal to :func:`summarize`);
    ``low`` / ``high``: the interval of each (NaN for :data:`VALUE_ONLY`); ``replicates``:
    run -> ``(resamples, len(CI_STATISTICS))`` on the paired epochs; ``block`` the block length,
    ``n_paired`` the number of paired epochs, ``level`` the interval's level.
    """

    runs: tuple[str, ...]
    values: pd.DataFrame
    low: pd.DataFrame
    high: pd.DataFrame
    replicates: dict[str, np.ndarray]
    block: int
    n_paired: int
    level: float

    def difference(self, run: str, baseline: str, statistic: str) -> tuple[float, float, float]:
        """``statistic(run) - statistic(baseline)`` and its paired interval."""
        j = CI_STATISTICS.index(statistic)
        diff = self.replicates[run][:, j] - self.replicates[baseline][:, j]
        low, high = _interval(diff, self.level)
        value = float(self.values.at[run, statistic] - self.values.at[baseline, statistic])
        return value, low, high

    def restricted(self, runs: Sequence[str]) -> BootstrapResult:
        """The same bootstrap restricted to ``runs`` (same resamples)."""
        runs = list(runs)
        missing = [r for r in runs if r not in self.runs]
        if missing:
            raise InputError(None, f"no bootstrap of the runs {missing}")
        return BootstrapResult(tuple(runs), self.values.loc[runs], self.low.loc[runs],
                               self.high.loc[runs], {r: self.replicates[r] for r in runs},
                               self.block, self.n_paired, self.level)

    def best(self, statistic: str) -> str:
        """The run with the lowest value (the first in run order on a tie)."""
        column = self.values[statistic]
        return str(column.index[int(np.argmin(column.to_numpy()))])


def _interval(replicates: np.ndarray, level: float) -> tuple[float, float]:
    alpha = (1.0 - level) / 2.0
    low, high = np.quantile(replicates, [alpha, 1.0 - alpha])
    return float(low), float(high)


def bootstrap_runs(errors: Mapping[str, np.ndarray], *,
                   own: Mapping[str, np.ndarray] | None = None,
                   settings: BootstrapSettings = BootstrapSettings()) -> BootstrapResult:
    """Moving-block bootstrap of several runs on paired epochs (module doc).

    Parameters
    ----------
    errors : mapping
        Run -> horizontal errors on the paired epochs (same length and epoch order for all runs,
        e.g. from :func:`paired_epochs`), m.
    own : mapping, optional
        Run -> errors on its own epochs, for the point values (default: ``errors``).
    settings : BootstrapSettings
        Resamples, level, seed and block length (None: :func:`block_length` of the paired
        errors).
    """
    resamples, level = settings.resamples, settings.level
    runs = tuple(errors)
    if not runs:
        raise InputError(None, "no runs to bootstrap")
    lengths = {np.asarray(e).size for e in errors.values()}
    if len(lengths) != 1:
        raise InputError(None, f"paired errors must have one length, got {sorted(lengths)}")
    n = lengths.pop()
    series = {r: np.asarray(errors[r], dtype=float) for r in runs}
    b = block_length(list(series.values())) if settings.block is None else settings.block
    b = min(b, n)
    starts = block_starts(n, b, resamples, np.random.default_rng(settings.seed))
    replicates = _replicates(series, starts, b, CI_STATISTICS)
    own = series if own is None else own
    statistics = (*CI_STATISTICS, *VALUE_ONLY)
    values = pd.DataFrame([[summarize(own[r])[s] for s in statistics] for r in runs],
                          index=list(runs), columns=list(statistics), dtype=float)
    low = pd.DataFrame(np.nan, index=list(runs), columns=list(statistics))
    high = low.copy()
    for r in runs:
        for j, s in enumerate(CI_STATISTICS):
            low.at[r, s], high.at[r, s] = _interval(replicates[r][:, j], level)
    return BootstrapResult(runs, values, low, high, replicates, b, n, level)


def best_sets(result: BootstrapResult, runs: Sequence[str] | None = None
              ) -> dict[str, set[str]]:
    """Statistic -> the best run and every run whose paired difference to it has an interval
    containing 0, among ``runs`` (default: all)."""
    runs = list(result.runs if runs is None else runs)
    sub = result.restricted(runs)
    out: dict[str, set[str]] = {}
    for s in CI_STATISTICS:
        best = sub.best(s)
        members = {best}
        for r in runs:
            if r != best:
                _, low, high = sub.difference(r, best, s)
                if low <= 0.0 <= high:
                    members.add(r)
        out[s] = members
    return out

