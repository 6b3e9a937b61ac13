"""Statistics of one run's horizontal errors.

The paper's table gives the median, the sample variance (N - 1, m^2, as MATLAB's ``var``) and
the maximum of the horizontal RSOS error; :func:`summarize` adds mean, standard deviation, RMSE,
the 95th percentile (numpy's default linear interpolation), minimum and the count.
"""

from __future__ import annotations

import numpy as np

from bcead.errors import InputError

__all__ = ["EXTRA_STATISTICS", "PAPER_STATISTICS", "STATISTIC_UNITS", "SUMMARY_STATISTICS",
           "summarize"]

PAPER_STATISTICS = ("median", "variance", "max")
"""The rows of the paper's table, in order."""

EXTRA_STATISTICS = ("mean", "std", "rmse", "p95", "min", "n_matched")
"""The second table's rows, in order."""

SUMMARY_STATISTICS = (*PAPER_STATISTICS, "rmse", "p95")
"""The rows of each dataset in a target's summary: the paper's three, then RMSE and the 95th
percentile (where a user loses trust: the large errors)."""

STATISTIC_UNITS = {"median": "m", "variance": "m^2", "max": "m", "mean": "m", "std": "m",
                   "rmse": "m", "p95": "m", "min": "m", "n_matched": "-",
                   # code errors at the reference (bcead.evaluate.code_errors)
                   "n_measurements": "-", "share": "-", "bias": "m", "robust_std": "m",
                   "p95_abs": "m", "large_share": "-", "persistent_std": "m", "fast_std": "m",
                   "satellite_bias_std": "m", "auc_cn0": "-", "auc_elevation": "-"}


def summarize(errors: np.ndarray) -> dict[str, float | int]:
    """Summarise horizontal errors.

    Parameters
    ----------
    errors : array_like, shape (N,)
        Horizontal RSOS per matched epoch pair, m; finite, N >= 1.

    Returns
    -------
    dict
        ``median, variance, max, mean, std, rmse, p95, min`` (m, variance m^2; variance and std are
        NaN for N = 1) and ``n_matched``.
    """
    e = np.asarray(errors, dtype=float).ravel()
    if e.size == 0:
        raise InputError(None, "no matched epochs to summarise")
    if not np.all(np.isfinite(e)):
        raise InputError(None, "horizontal errors contain non-finite values")
    variance = float(np.var(e, ddof=1)) if e.size > 1 else float("nan")
    return {
        "median": float(np.median(e)),
        "variance": variance,
        "max": float(np.max(e)),
        "mean": float(np.mean(e)),
        "std": float(np.sqrt(variance)),
        "rmse": float(np.sqrt(np.mean(e * e))),
        "p95": float(np.percentile(e, 95.0)),
        "min": float(np.min(e)),
        "n_matched": int(e.size),
    }
