"""Sparse normal equations with a FIXED sparsity pattern and precomputed scatter indices.

The pattern (lower triangle, CSC order) is built once per problem from the layout: measurement
blocks ``A' W A`` over ``[epoch state, ambiguity]`` (full ``d x d`` weights, so cluster covariances
may couple code and phase), the first-epoch prior, ambiguity priors, the random walk between
consecutive epochs, the motion model's factors (constant velocity: constant; odometry:
relinearised, added at every assembly) and the LM damping diagonal. Re-weighting
changes only the numbers: every assembly sums the measurements' products per epoch into a reused
work buffer and lays it out in CSC order by one precomputed gather. The loops over the
measurements are compiled (:mod:`bcead.core.compiled`) and equal their numpy form bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bcead.core import compiled
from bcead.core.layout import Layout
from bcead.core.linearization import Priors
from bcead.core.noise import info_terms

CHUNK = 8192
"""Measurements per chunk of the per-epoch sums: the chunk's product rows (about 20 x 8192
doubles) stay in a 2 MB L2 cache between their computation and their sum."""

_EMPTY = np.empty(0)
"""An empty per-measurement array (code only: no couplings, no phase sums)."""
_NO_ARCS = np.empty(0, dtype=np.int64)
"""No measurement's arc (code only): the gradient's ambiguity sums are empty."""
_EMPTY_E = np.empty((0, 2))
"""No residual: :func:`~bcead.core.compiled.weighted_epoch_sums` sums the matrix rows only."""


@dataclass(frozen=True)
class LinearSystem:
    """One linearisation: ``H`` (N, d, n_state), effective residual ``e`` (N, d), weights
    ``info`` (N, d, d), the state ``x`` and the LM damping ``lam``. Every row of ``H`` has 1 in
    the clock column (both models); ``H[:, 0, :].T`` contiguous (the models lay ``h`` out by
    state) saves the assembly a transpose."""

    H: np.ndarray
    e: np.ndarray
    info: np.ndarray
    x: np.ndarray
    lam: float = 0.0


class NormalEquations:
    """Fixed-pattern assembly of ``N = J' W J`` and ``g = -J' W e`` for one layout.

    Both measurement models share one Jacobian row ``h`` between code and phase (the phase row
    adds +1 on its ambiguity), so a measurement with weight ``W`` contributes
    ``(W00 + 2 W01 + W11) h h'`` to its epoch block, ``(W01 + W11) h`` to the ambiguity-epoch
    coupling and ``W11`` to the ambiguity. Only the measured states (``Layout.n_measured``:
    every state but the velocities) enter ``h``. Per call, the products ``total h_i h_j`` of each
    lower-triangle pair (``total h_i`` for the clock's, whose ``h`` is 1) are summed per epoch
    (as ``np.add.reduceat`` sums; measurements are sorted by epoch; in chunks that stay in cache)
    into a work buffer that also receives the ambiguity weights, and ONE sequential pass lays the
    buffer out in the CSC order of the pattern, adding the constant entries (priors, motion
    model) and computing the ambiguity-epoch couplings in place. Buffers are reused between
    calls.
    """

    def __init__(self, layout: Layout, priors: Priors):
        self.layout, self.priors = layout, priors
        n_s, n_e, n = layout.n_state, layout.n_epochs, layout.n_vars
        n_m = layout.n_measured
        self.n, self.cut = n, n_e * n_s
        self.ti, self.tj = np.tril_indices(n_m)
        base = (np.arange(n_e) * n_s)[:, None]
        block_i, block_j = np.tril_indices(n_s)
        parts_r = [base + self.ti, np.arange(n), np.arange((n_e - 1) * n_s) + n_s]
        parts_c = [base + self.tj, np.arange(n), np.arange((n_e - 1) * n_s)]
        if n_m < n_s:  # the unmeasured (velocity) entries of the epoch blocks
            rest = block_j >= n_m
            parts_r.append(base + block_i[rest])
            parts_c.append(base + block_j[rest])
        motion = priors.motion
        self._motion_values = None
        if motion is not None and motion.linear:     # constant: added once, with the priors
            m_rows, m_cols, self._motion_values = motion.hessian_entries(n_s)
        elif motion is not None:                      # relinearised: added at every assembly
            m_rows, m_cols = motion.pattern()
        if motion is not None:
            parts_r.append(m_rows)
            parts_c.append(m_cols)
        if layout.dim == 2:
            amb_col = layout.amb_cols()
            parts_r.append(np.repeat(amb_col[:, None], n_m, axis=1))
            parts_c.append(layout.epoch_cols()[:, :n_m])
        sizes = [p.size for p in parts_r]
        rows = np.concatenate([p.ravel() for p in parts_r])
        cols = np.concatenate([p.ravel() for p in parts_c])
        code = cols.astype(np.int64) * n + rows          # CSC order: by column, then row
        uniq, inverse = _unique_inverse(code)
        self.I, self.J = (uniq % n).astype(np.int64), (uniq // n).astype(np.int64)
        self.nnz = len(uniq)
        pieces = np.split(inverse, np.cumsum(sizes)[:-1])
        self._epoch_pos_t = np.ascontiguousarray(pieces[0].reshape(n_e, -1).T)
        self._diag_pos, self._off_pos = pieces[1], pieces[2]
        self._motion_pos = pieces[-2 if layout.dim == 2 else -1] if motion is not None else None
        if motion is not None and not motion.linear:
            self._motion_pos = self._motion_pos.astype(np.int64)
        self._ae_pos = pieces[-1].reshape(-1, n_m).T.copy() if layout.dim == 2 else None
        # (arc, epoch) pairs are unique (one row per satellite and epoch): one gather places them
        self._ae_unique = self._ae_pos is None or \
            int(np.bincount(self._ae_pos.ravel(), minlength=1).max()) <= 1
        self._starts = np.r_[0, np.flatnonzero(np.diff(layout.epoch)) + 1]
        self._const = self._constant_values()
        self._init_buffers()

    def _init_buffers(self) -> None:
        """Work buffers, the chunks of measurements and the gather into CSC order (the
        source of each entry: an index into the work buffer, or ``-(m << bits | k) - 1`` for
        the coupling of measurement ``m`` with its epoch's state ``k``).

        Rows summed per epoch: ``total h_i`` (n_m, the pairs with the clock, whose ``h`` is 1),
        ``total h_i h_j`` of the other lower-triangle pairs, then the gradient rows ``h_i We``.
        """
        lay = self.layout
        n_m, n_e, N = lay.n_measured, lay.n_epochs, lay.n_meas
        clock = lay.state_names.index("clock")
        free = (self.ti != clock) & (self.tj != clock)
        n_pairs = int(free.sum())
        n_rows = 2 * n_m + n_pairs
        pair_row = np.where(self.tj == clock, self.ti, self.tj)   # the weighted row h_i total
        pair_row[free] = n_m + np.arange(n_pairs)
        n_amb = lay.n_amb if lay.dim == 2 else 0
        n_sums = n_rows * n_e
        self._work = np.zeros(n_sums + n_amb + 1)
        self._sums = self._work[:n_sums].reshape(n_rows, n_e)
        self._amb = self._work[n_sums: n_sums + n_amb]
        ends = np.r_[self._starts, N]
        self._chunks = np.unique(np.r_[np.searchsorted(self._starts, np.arange(0, N, CHUNK)),
                                       n_e])
        width = int(np.max(np.diff(ends[self._chunks]), initial=0))
        self._rows = np.empty((n_rows, width))
        self._scratch = np.empty((2, width))
        self._pair_i = self.ti[free].astype(np.intp)
        self._pair_j = self.tj[free].astype(np.intp)
        gather = np.full(self.nnz, len(self._work) - 1, dtype=np.intp)   # 0.0 by default
        self._bits = max(1, (n_m - 1).bit_length())
        gather[self._epoch_pos_t] = pair_row[:, None] * n_e + np.arange(n_e)[None, :]
        if lay.dim == 2:
            gather[self._diag_pos[self.cut: self.cut + n_amb]] = n_sums + np.arange(n_amb)
            if self._ae_unique:     # computed in place by the layout pass: -(m << bits | k) - 1
                gather[self._ae_pos] = -1 - ((np.arange(N)[None, :] << self._bits)
                                             | np.arange(n_m)[:, None])
        small = max(self.nnz, len(self._work), N << self._bits) < 2**31
        self._source = gather.astype(np.int32 if small else np.int64)
        self._source_const = self._const[gather >= 0]

    def _constant_values(self) -> np.ndarray:
        """Prior, random-walk and motion-model entries (they never change)."""
        lay, p = self.layout, self.priors
        n_s = lay.n_state
        diag = np.zeros(self.n)
        diag[:n_s] += 1.0 / p.var0
        inv_q = 1.0 / p.rw_var                           # (n_e - 1, n_s); 0 where inf
        diag[: self.cut - n_s] += inv_q.ravel()
        diag[n_s: self.cut] += inv_q.ravel()
        diag[self.cut: self.cut + lay.n_amb] += 1.0 / p.amb_var
        values = np.zeros(self.nnz)
        values += np.bincount(self._diag_pos, diag, minlength=self.nnz)
        values += np.bincount(self._off_pos, -inv_q.ravel(), minlength=self.nnz)
        if self._motion_values is not None:
            values += np.bincount(self._motion_pos, self._motion_values, minlength=self.nnz)
        return values

    def design(self, H: np.ndarray) -> np.ndarray:
        """(N, d, L) Jacobian of each measurement over ``[epoch state, ambiguity]``."""
        if self.layout.dim == 1:
            return H
        A = np.zeros((H.shape[0], 2, H.shape[2] + 1))
        A[:, :, :-1] = H
        A[:, 1, -1] = 1.0
        return A

    def _measured(self, H: np.ndarray) -> np.ndarray:
        """(n_measured, N) rows of ``h`` (a view when the model lays ``h`` out by state)."""
        return np.ascontiguousarray(H[:, 0, : self.layout.n_measured].T)

    def matrix(self, system: LinearSystem) -> np.ndarray:
        """CSC values of ``N + lam I`` (lower triangle)."""
        return self._assemble(system, with_gradient=False)[0]

    def gradient(self, system: LinearSystem) -> np.ndarray:
        """Right-hand side ``g = -grad(cost)`` at ``system.x``."""
        hT = self._measured(system.H)
        sums = np.empty((hT.shape[0], self.layout.n_epochs))
        _, we_phase = self._epoch_sums(hT, info_terms(system.info), system.e, False, sums)
        return self._gradient_values(sums, we_phase, system.x)

    def assemble(self, system: LinearSystem) -> tuple[np.ndarray, np.ndarray]:
        """``(matrix(system), gradient(system))`` with one pass of per-epoch sums."""
        return self._assemble(system, with_gradient=True)

    def _assemble(self, system: LinearSystem, with_gradient: bool
                  ) -> tuple[np.ndarray, np.ndarray | None]:
        hT = self._measured(system.H)
        n_m = hT.shape[0]
        terms = info_terms(system.info)
        phase = self.layout.dim == 2
        coupling, we_phase = self._epoch_sums(hT, terms, system.e if with_gradient else _EMPTY_E,
                                              True, self._sums)
        if phase:
            compiled.arc_sums(self.layout.amb, terms[3], self._amb)
        values = np.empty(self.nnz)
        compiled.lay_out(self._work, self._source, self._source_const, hT, coupling, self._bits,
                        values)
        if phase and not self._ae_unique:
            np.add.at(values, self._ae_pos, hT * coupling)
        motion = self.priors.motion
        if motion is not None and not motion.linear:
            compiled.add_at(values, self._motion_pos, motion.hessian_values(system.x))
        if system.lam:
            values[self._diag_pos] += system.lam
        gradient = None
        if with_gradient:
            gradient = self._gradient_values(self._sums[n_m + len(self._pair_i):], we_phase,
                                             system.x)
        return values, gradient

    def _epoch_sums(self, hT: np.ndarray, terms: tuple[np.ndarray, ...], e: np.ndarray,
                    matrix: bool, out: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """Per-epoch sums of the matrix rows (``matrix``) and gradient rows (``e`` with rows)
        into ``out``; returns the couplings ``W01 + W11`` and ``(W e)_1`` (phase; else empty
        and ``None``)."""
        n, phase = len(terms[0]), self.layout.dim == 2
        coupling = np.empty(n) if phase and matrix else _EMPTY
        we_phase = np.empty(n) if phase and len(e) else _EMPTY
        w00, w01, w10, w11 = terms if phase else terms * 4
        compiled.weighted_epoch_sums(hT, w00, w01, w10, w11, e, phase, matrix, self._pair_i,
                                    self._pair_j, self._starts, self._chunks, self._rows,
                                    self._scratch, out, coupling, we_phase)
        return coupling, we_phase if phase and len(e) else None

    def _gradient_values(self, sums: np.ndarray, we_phase: np.ndarray | None, x: np.ndarray
                         ) -> np.ndarray:
        """``-sums`` (epoch states) and the ambiguities' phase sums, minus the prior's."""
        g = np.empty(self.n)
        amb = self.layout.amb if we_phase is not None else _NO_ARCS   # constants: no phase sums
        compiled.gradient_values(sums, self.layout.n_state, amb,
                                _EMPTY if we_phase is None else we_phase, self.prior_gradient(x),
                                g)
        return g

    def prior_gradient(self, x: np.ndarray) -> np.ndarray:
        """Gradient of the prior, random-walk and motion-model cost at ``x``."""
        lay, p = self.layout, self.priors
        grad = np.empty(self.n)
        compiled.prior_gradient(x, lay.n_state, p.mean0, p.var0, p.rw_var, p.amb_mean,
                               p.amb_var, grad)
        if p.motion is not None and p.motion.linear:
            cut = lay.n_epochs * lay.n_state
            grad[:cut] += p.motion.gradient(x[:cut].reshape(lay.n_epochs, lay.n_state)).ravel()
        elif p.motion is not None:          # over the flat state: it has constants of its own
            grad += p.motion.gradient(x)
        return grad

    def prior_cost(self, x: np.ndarray) -> float:
        """``0.5 sum r^2 / var`` of the first-epoch prior, random walk, ambiguity priors and the
        motion model's factors (constant velocity, odometry)."""
        lay, p = self.layout, self.priors
        cost = compiled.prior_cost(x, lay.n_state, p.mean0, p.var0, p.rw_var, p.amb_mean,
                                  p.amb_var)
        if p.motion is not None and p.motion.linear:
            cut = lay.n_epochs * lay.n_state
            cost += p.motion.cost(x[:cut].reshape(lay.n_epochs, lay.n_state))
        elif p.motion is not None:
            cost += p.motion.cost(x)
        return cost


def _unique_inverse(code: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``np.unique(code, return_inverse=True)`` by one stable argsort (numpy's hash-based
    unique grows faster than linearly with the 10^6-10^7 entries of a long collect)."""
    order = np.argsort(code, kind="stable")
    ordered = code[order]
    first = np.empty(len(code), dtype=bool)
    first[:1] = True
    np.not_equal(ordered[1:], ordered[:-1], out=first[1:])
    inverse = np.empty(len(code), dtype=np.intp)
    inverse[order] = np.cumsum(first) - 1
    return ordered[first], inverse
