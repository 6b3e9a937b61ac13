"""Least-angle regression (LAR; Efron, Hastie, Johnstone & Tibshirani, Ann. Statist. 32, 2004)
from the Gram matrix, stopped after a given number of steps: what MCFS needs of it.

It takes the steps of scikit-learn's ``lars_path_gram(Xy, Gram, n_samples=n, max_iter=d,
method="lar")`` (the tests hold the two equal): the inactive variable of largest absolute
correlation enters; the coefficients move along the equiangular direction of the active ones
until an inactive correlation ties; a coefficient that would change sign on the way flips its
variable's sign for the next step, which then adds no variable; a variable whose Cholesky pivot
falls below 1e-7 (collinear with the active ones) is left out without using a step; the path
stops when the largest correlation per sample falls to single-precision epsilon. It exists
because importing scikit-learn's linear models loads ``scipy.stats`` and most of
scikit-learn, about 2 s of CPU time in every ``bcead estimate`` run of bce-ad on this machine
class (``python -X importtime``): more than the whole fit on the real part-1 recordings, whose
regressions have a few columns and at most d steps.
"""

from __future__ import annotations

import numpy as np

_PIVOT = 1e-7
"""Smallest Cholesky pivot of an entering variable (scikit-learn's)."""
_TINY = float(np.finfo(np.float32).tiny)
"""Guard of the step's denominators (scikit-learn's)."""
_STOP = float(np.finfo(np.float32).eps)
"""The path ends when the largest correlation per sample is this small (scikit-learn's)."""
_DECIMALS = int(np.finfo(float).precision)
"""The correlations of the equiangular direction are rounded to this many decimals, so that the
next entrant does not depend on rounding (scikit-learn's)."""


def lar_coefficients(gram: np.ndarray, xy: np.ndarray, n_samples: int,
                     n_steps: int) -> np.ndarray:
    """(p,) LAR coefficients after ``n_steps`` steps, from ``gram`` = X'X (p, p) and ``xy`` =
    X'y (p,) of centred columns and target, ``n_samples`` rows."""
    p = len(xy)
    cov = np.asarray(xy, dtype=float).copy()
    coef = np.zeros(p)
    active: list[int] = []
    signs: list[float] = []
    out = np.zeros(p, dtype=bool)  # left out: collinear with the active ones
    flipped, steps = False, 0
    while True:
        inactive = np.flatnonzero(~out & ~np.isin(np.arange(p), active))
        big_c, j = 0.0, -1
        if inactive.size:
            j = int(inactive[np.argmax(np.abs(cov[inactive]))])
            big_c = abs(float(cov[j]))
        if big_c / n_samples <= _STOP or steps >= n_steps or len(active) >= p:
            break
        if not flipped:
            if _pivot(gram, active, j) < _PIVOT:
                out[j] = True
                continue
            active.append(j)
            signs.append(float(np.sign(cov[j])))
            inactive = inactive[inactive != j]
        s = np.asarray(signs)
        sub = gram[np.ix_(active, active)]
        direction = np.linalg.solve(sub, s)
        aa = 1.0 / np.sqrt(float(direction @ s))
        direction *= aa
        corr = np.around(gram[np.ix_(inactive, active)] @ direction, _DECIMALS)
        c = cov[inactive]
        gamma = min(_min_positive((big_c - c) / (aa - corr + _TINY)),
                    _min_positive((big_c + c) / (aa + corr + _TINY)), big_c / aa)
        cross = -coef[active] / (direction + _TINY)
        first_cross = _min_positive(cross)
        flipped = first_cross < gamma
        if flipped:  # a coefficient changes sign on the way: its sign flips for the next step
            for k in np.flatnonzero(cross == first_cross):
                signs[k] = -signs[k]
        steps += 1
        coef[active] += gamma * direction
        cov[inactive] = c - gamma * corr
    return coef


def _pivot(gram: np.ndarray, active: list[int], j: int) -> float:
    """The Cholesky pivot of column j appended to the active ones (at least double epsilon)."""
    eps = float(np.finfo(float).eps)
    if not active:
        return max(float(np.sqrt(abs(gram[j, j]))), eps)
    low = np.linalg.cholesky(gram[np.ix_(active, active)])
    w = np.linalg.solve(low, gram[active, j])
    return max(float(np.sqrt(abs(gram[j, j] - w @ w))), eps)


def _min_positive(values: np.ndarray) -> float:
    """The smallest positive value (the largest double when there is none)."""
    positive = values[values > 0]
    return float(positive.min()) if positive.size else float(np.finfo(float).max)
