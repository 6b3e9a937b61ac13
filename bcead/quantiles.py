"""Chi-square quantiles without importing :mod:`scipy.stats`.

``scipy.stats`` takes about 1.4 s to import on this machine class (it builds the docstrings of
every distribution), more than a whole l2 run on a real part-1 recording; the SPP start,
RAIM-FDE and GNC need only the chi-square quantile. :func:`chi2_ppf` calls the function
``scipy.stats.chi2.ppf`` itself evaluates, ``2 gammaincinv(df / 2, p)`` (scipy 1.17
``chi2_gen._ppf``), so the values are the same to the bit (tests/test_quantiles.py).
"""

from __future__ import annotations

import numpy as np
from scipy.special import gammaincinv


def chi2_ppf(p: float | np.ndarray, df: float | np.ndarray) -> float | np.ndarray:
    """The ``p`` quantile of the chi-square distribution with ``df`` degrees of freedom
    (``scipy.stats.chi2.ppf``: 0 at p = 0, inf at p = 1, NaN outside [0, 1] or for df <= 0)."""
    p, df = np.broadcast_arrays(np.asarray(p, dtype=float), np.asarray(df, dtype=float))
    valid = (df > 0) & (p >= 0) & (p <= 1)
    with np.errstate(invalid="ignore"):
        out = np.where(valid, 2.0 * gammaincinv(df / 2.0, p), np.nan)
    out = np.where(valid & (p == 1), np.inf, np.where(valid & (p == 0), 0.0, out))
    return out[()] if out.ndim == 0 else out
