"""Marginal covariances of the epoch positions from the CHOLMOD factor (selected inversion).

The posterior covariance of a solve is the inverse of its normal matrix ``A = H' W H +
priors`` at the final linearisation and weights. Only its entries on the pattern of the
Cholesky factor are needed for the per-epoch position blocks, and those follow from the factor
alone by the Takahashi recursion (Takahashi, Fagan and Chen 1973; Erisman and Tinney, CACM
1975): with ``P A P' = L L'``, ``D = diag(L)^2`` and the unit factor ``U = L D^-1/2``, for every
column ``j`` from the last to the first and every row ``i > j`` of its pattern,

    S_ij = - sum_k U_kj S_ik,      S_jj = 1 / D_j - sum_k U_kj S_kj      (k > j in column j)

where every ``S_ik`` needed lies on the (filled) pattern of ``L``, already computed. The cost
is ``sum_j |col_j|^2`` lookups, compiled (:func:`selected_inverse`); the factor comes from
cvxopt's ``cholmod.getfactor`` on a fresh numeric factorisation with the problem's ordering.
"""

from __future__ import annotations

import numpy as np
from cvxopt import cholmod, matrix, spmatrix

from bcead.jit import kernel

__all__ = ["cholesky_factor", "epoch_blocks", "epoch_position_covariance", "selected_inverse"]


@kernel
def _entry(colptr: np.ndarray, rowind: np.ndarray, values: np.ndarray, col: int,
           row: int) -> float:
    """``values`` at ``(row, col)`` of a CSC pattern with sorted rows (binary search)."""
    lo, hi = colptr[col], colptr[col + 1]
    while lo < hi:
        mid = (lo + hi) // 2
        if rowind[mid] < row:
            lo = mid + 1
        else:
            hi = mid
    return values[lo]


@kernel
def _selected_inverse(colptr: np.ndarray, rowind: np.ndarray, lval: np.ndarray,
                      out: np.ndarray) -> None:
    n = len(colptr) - 1
    for j in range(n - 1, -1, -1):
        start, end = colptr[j], colptr[j + 1]
        ljj = lval[start]
        for a in range(end - 1, start, -1):
            i = rowind[a]
            s = 0.0
            for b in range(start + 1, end):
                k = rowind[b]
                if k < i:
                    s += lval[b] * _entry(colptr, rowind, out, k, i)
                else:
                    s += lval[b] * _entry(colptr, rowind, out, i, k)
            out[a] = -s / ljj
        s = 0.0
        for b in range(start + 1, end):
            s += lval[b] * out[b]
        out[start] = (1.0 / ljj - s) / ljj


def selected_inverse(colptr: np.ndarray, rowind: np.ndarray, lval: np.ndarray) -> np.ndarray:
    """Entries of ``(L L')^-1`` on the pattern of the lower Cholesky factor ``L`` (CSC with
    the diagonal first in each column and sorted rows), in the same order as ``lval``."""
    out = np.empty_like(lval)
    _selected_inverse(np.ascontiguousarray(colptr, dtype=np.int64),
                      np.ascontiguousarray(rowind, dtype=np.int64),
                      np.ascontiguousarray(lval, dtype=np.float64), out)
    return out


def _factor(A: spmatrix, order: np.ndarray) -> tuple[np.ndarray, ...]:
    """CSC arrays of the lower factor of ``A[order][:, order]`` (CHOLMOD would postorder a
    given permutation: switched off here, so that the factor's order is ``order``)."""
    saved = dict(cholmod.options)
    cholmod.options.update(postorder=False, nmethods=1)
    try:
        factor = cholmod.symbolic(A, p=matrix(order))
        cholmod.numeric(A, factor)
        return tuple(np.asarray(v).ravel() for v in cholmod.getfactor(factor).CCS)
    finally:
        cholmod.options.clear()
        cholmod.options.update(saved)


@kernel
def _entries(colptr: np.ndarray, rowind: np.ndarray, values: np.ndarray, cols: np.ndarray,
             rows: np.ndarray, out: np.ndarray) -> None:
    for m in range(len(cols)):
        out[m] = _entry(colptr, rowind, values, cols[m], rows[m])


def epoch_position_covariance(normal, values: np.ndarray, ordering: np.ndarray | None
                              ) -> np.ndarray:
    """(n_epochs, 3, 3) covariance of each epoch's position states, m^2.

    Parameters
    ----------
    normal : bcead.core.assemble.NormalEquations
        Its fixed lower pattern ``I, J`` and layout.
    values : ndarray
        The normal matrix's CSC values on that pattern (at the final linearisation and
        weights, undamped).
    ordering : ndarray or None
        The fill-reducing permutation of the solves (None: AMD's, ``cvxopt.amd``).
    """
    factor = cholesky_factor(normal, values, ordering)
    return epoch_blocks(normal, factor, selected_inverse(*factor[:3]))


def cholesky_factor(normal, values: np.ndarray, ordering: np.ndarray | None
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(colptr, rowind, values, order)`` of the lower factor of ``A[order][:, order]``, the
    normal matrix with CSC ``values`` (``order``: factor index -> state index)."""
    from cvxopt import amd

    A = spmatrix(matrix(np.asarray(values, dtype=float)), matrix(normal.I), matrix(normal.J),
                 (normal.n, normal.n))
    order = (np.asarray(amd.order(A)).ravel() if ordering is None
             else np.asarray(ordering)).astype(np.int64)
    colptr, rowind, lval = _factor(A, order)
    return colptr.astype(np.int64), rowind.astype(np.int64), lval, order


def epoch_blocks(normal, factor: tuple, sigma: np.ndarray) -> np.ndarray:
    """The (n_epochs, 3, 3) position blocks of the selected inverse ``sigma`` of ``factor``."""
    colptr, rowind, _, order = factor
    lay = normal.layout
    where = np.empty(normal.n, dtype=np.int64)
    where[order] = np.arange(normal.n)                        # state index -> factor index
    cols = np.arange(lay.n_epochs)[:, None] * lay.n_state + np.arange(3)[None, :]
    out = np.empty((lay.n_epochs, 3, 3))
    for a in range(3):
        for b in range(a, 3):
            p, q = where[cols[:, a]], where[cols[:, b]]
            entries = np.empty(lay.n_epochs)
            _entries(colptr, rowind, sigma, np.minimum(p, q), np.maximum(p, q), entries)
            out[:, a, b] = out[:, b, a] = entries
    return out
