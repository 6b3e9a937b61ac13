"""Sparse normal equations with a FIXED sparsity pattern and precomputed scatter indices.

The pattern (lower triangle, CSC order) is built once per problem from the layout: measurement
blocks ``A' W A`` over ``[epoch state, ambiguity]`` (full ``d x d`` weights, so cluster covariances
may couple code and phase), the first-epoch prior, ambiguity priors, the random walk between
consecutive epochs (random walk or constant velocity) and the LM damping diagonal. Re-weighting
changes only the numbers: every assembly sums the measurements' products per epoch into a reused
work buffer and lays it out in CSC order by one precomputed gather.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import pairwise

import numpy as np

from bcead.core.layout import Layout
from bcead.core.models import Priors
from bcead.core.noise import info_terms

CHUNK = 8192
"""Measurements per chunk of the per-epoch sums: the chunk's product rows (about 20 x 8192
doubles) stay in a 2 MB L2 cache between their computation and their sum."""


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
    (``np.add.reduceat``, measurements are sorted by epoch; in chunks that stay in cache) into a
    work buffer that also receives the couplings and the ambiguity weights, and ONE gather
    (``np.take``) lays the buffer out in the CSC order of the pattern; the constant entries
    (priors, motion model) are added to it. Buffers are reused between calls.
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
        if motion is not None:
            m_rows, m_cols, self._motion_values = motion.hessian_entries(n_s)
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
        self._ae_pos = pieces[-1].reshape(-1, n_m).T.copy() if layout.dim == 2 else None
        # (arc, epoch) pairs are unique (one row per satellite and epoch): one gather places them
        self._ae_unique = self._ae_pos is None or \
            int(np.bincount(self._ae_pos.ravel(), minlength=1).max()) <= 1
        self._starts = np.r_[0, np.flatnonzero(np.diff(layout.epoch)) + 1]
        self._const = self._constant_values()
        self._init_buffers()

    def _init_buffers(self) -> None:
        """Work buffers, the chunks of measurements and the gather into CSC order.

        Rows summed per epoch: ``total h_i`` (n_m, the pairs with the clock, whose ``h`` is 1),
        ``total h_i h_j`` of the other lower-triangle pairs, then the gradient rows ``h_i We``.
        """
        lay = self.layout
        n_m, n_e, N = lay.n_measured, lay.n_epochs, lay.n_meas
        clock = lay.state_names.index("clock")
        free = (self.ti != clock) & (self.tj != clock)
        self._products = [(int(i), int(j)) for i, j in zip(self.ti[free], self.tj[free],
                                                           strict=True)]
        n_rows = 2 * n_m + len(self._products)
        pair_row = np.where(self.tj == clock, self.ti, self.tj)   # the weighted row h_i total
        pair_row[free] = n_m + np.arange(len(self._products))
        n_amb = lay.n_amb if lay.dim == 2 else 0
        n_sums = n_rows * n_e
        self._work = np.zeros(n_sums + n_m * N + n_amb + 1)
        self._sums = self._work[:n_sums].reshape(n_rows, n_e)
        self._ae = self._work[n_sums: n_sums + n_m * N].reshape(n_m, N)
        self._amb = self._work[n_sums + n_m * N: n_sums + n_m * N + n_amb]
        ends = np.r_[self._starts, N]
        cut = np.unique(np.r_[np.searchsorted(self._starts, np.arange(0, N, CHUNK)), n_e])
        self._chunks = [(int(a), int(b), int(ends[a]), int(ends[b]), self._starts[a:b] - ends[a])
                        for a, b in pairwise(cut)]
        width = max((m1 - m0 for _, _, m0, m1, _ in self._chunks), default=0)
        self._rows = np.empty((n_rows, width))
        zero = len(self._work) - 1
        gather = np.full(self.nnz, zero, dtype=np.intp)
        gather[self._epoch_pos_t] = pair_row[:, None] * n_e + np.arange(n_e)[None, :]
        if lay.dim == 2:
            if self._ae_unique:
                gather[self._ae_pos] = n_sums + np.arange(n_m * N).reshape(n_m, N)
            gather[self._diag_pos[self.cut:]] = n_sums + n_m * N + np.arange(n_amb)
        self._gather = gather

    def _constant_values(self) -> np.ndarray:
        """Prior, random-walk and motion-model entries (they never change)."""
        lay, p = self.layout, self.priors
        n_s = lay.n_state
        diag = np.zeros(self.n)
        diag[:n_s] += 1.0 / p.var0
        inv_q = 1.0 / p.rw_var                           # (n_e - 1, n_s); 0 where inf
        diag[: self.cut - n_s] += inv_q.ravel()
        diag[n_s: self.cut] += inv_q.ravel()
        diag[self.cut:] += 1.0 / p.amb_var
        values = np.zeros(self.nnz)
        values += np.bincount(self._diag_pos, diag, minlength=self.nnz)
        values += np.bincount(self._off_pos, -inv_q.ravel(), minlength=self.nnz)
        if self._motion_pos is not None:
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

    def _weights(self, terms: tuple[np.ndarray, ...]) -> tuple[np.ndarray, np.ndarray | None]:
        """Per measurement ``W00 + 2 W01 + W11`` (epoch block) and ``W01 + W11`` (coupling)
        from the :func:`~bcead.core.noise.info_terms` of the weights."""
        if self.layout.dim == 1:
            return terms[0], None
        w00, w01, _, w11 = terms
        return w00 + 2.0 * w01 + w11, w01 + w11

    def _measured(self, H: np.ndarray) -> np.ndarray:
        """(n_measured, N) rows of ``h`` (a view when the model lays ``h`` out by state)."""
        return np.ascontiguousarray(H[:, 0, : self.layout.n_measured].T)

    def matrix(self, system: LinearSystem) -> np.ndarray:
        """CSC values of ``N + lam I`` (lower triangle)."""
        return self._assemble(system, with_gradient=False)[0]

    def gradient(self, system: LinearSystem) -> np.ndarray:
        """Right-hand side ``g = -grad(cost)`` at ``system.x``."""
        ws, we_phase = _weighted_residual_sums(info_terms(system.info), system.e)
        hT = self._measured(system.H)
        sums = np.add.reduceat(hT * ws, self._starts, axis=1)
        return self._gradient_values(sums, we_phase, system.x)

    def assemble(self, system: LinearSystem) -> tuple[np.ndarray, np.ndarray]:
        """``(matrix(system), gradient(system))`` with one pass of per-epoch sums."""
        return self._assemble(system, with_gradient=True)

    def _assemble(self, system: LinearSystem, with_gradient: bool
                  ) -> tuple[np.ndarray, np.ndarray | None]:
        hT = self._measured(system.H)
        n_m = hT.shape[0]
        terms = info_terms(system.info)
        total, coupling = self._weights(terms)
        ws, we_phase = _weighted_residual_sums(terms, system.e) if with_gradient \
            else (None, None)
        self._epoch_sums(hT, total, ws)
        if coupling is not None:
            np.multiply(hT, coupling, out=self._ae)
            self._amb[:] = np.bincount(self.layout.amb, terms[3],
                                       minlength=self.layout.n_amb)
        values = np.take(self._work, self._gather)
        values += self._const
        if coupling is not None and not self._ae_unique:
            np.add.at(values, self._ae_pos, self._ae)
        if system.lam:
            values[self._diag_pos] += system.lam
        gradient = None
        if with_gradient:
            gradient = self._gradient_values(self._sums[n_m + len(self._products):], we_phase,
                                             system.x)
        return values, gradient

    def _epoch_sums(self, hT: np.ndarray, total: np.ndarray, we: np.ndarray | None) -> None:
        """Per-epoch sums of the weighted rows, the products and (``we``) the gradient rows
        into ``self._sums``, chunk by chunk (a chunk's rows stay in cache)."""
        n_m, n_p = hT.shape[0], len(self._products)
        n_rows = n_m + n_p + (n_m if we is not None else 0)
        for a, b, m0, m1, local in self._chunks:
            h, rows = hT[:, m0:m1], self._rows[:n_rows, : m1 - m0]
            np.multiply(h, total[m0:m1], out=rows[:n_m])
            for k, (i, j) in enumerate(self._products):
                np.multiply(rows[i], h[j], out=rows[n_m + k])
            if we is not None:
                np.multiply(h, we[m0:m1], out=rows[n_m + n_p:])
            np.add.reduceat(rows, local, axis=1, out=self._sums[:n_rows, a:b])

    def _gradient_values(self, sums: np.ndarray, we_phase: np.ndarray | None, x: np.ndarray
                         ) -> np.ndarray:
        lay = self.layout
        g = np.empty(self.n)
        if lay.n_measured == lay.n_state:
            g[: self.cut] = -sums.T.ravel()
        else:
            epochs = g[: self.cut].reshape(lay.n_epochs, lay.n_state)
            epochs[:, lay.n_measured:] = 0.0
            epochs[:, : lay.n_measured] = -sums.T
        if self.layout.dim == 2:
            g[self.cut:] = -np.bincount(self.layout.amb, we_phase, minlength=self.layout.n_amb)
        return g - self.prior_gradient(x)

    def prior_gradient(self, x: np.ndarray) -> np.ndarray:
        """Gradient of the prior, random-walk and motion-model cost at ``x``."""
        lay, p = self.layout, self.priors
        n_s, cut = lay.n_state, lay.n_epochs * lay.n_state
        states = x[:cut].reshape(lay.n_epochs, n_s)
        grad = np.zeros(self.n)
        grad[:n_s] += (states[0] - p.mean0) / p.var0
        step = np.diff(states, axis=0) / p.rw_var
        grad[: cut - n_s] -= step.ravel()
        grad[n_s:cut] += step.ravel()
        grad[cut:] += (x[cut:] - p.amb_mean) / p.amb_var
        if p.motion is not None:
            grad[:cut] += p.motion.gradient(states).ravel()
        return grad

    def prior_cost(self, x: np.ndarray) -> float:
        """``0.5 sum r^2 / var`` of the first-epoch prior, random walk, ambiguity priors and the
        constant-velocity factors."""
        lay, p = self.layout, self.priors
        cut = lay.n_epochs * lay.n_state
        states = x[:cut].reshape(lay.n_epochs, lay.n_state)
        total = np.sum((states[0] - p.mean0) ** 2 / p.var0)
        total += np.sum(np.diff(states, axis=0) ** 2 / p.rw_var)
        total += np.sum((x[cut:] - p.amb_mean) ** 2 / p.amb_var)
        cost = 0.5 * float(total)
        if p.motion is not None:
            cost += p.motion.cost(states)
        return cost


def _weighted_residual_sums(terms: tuple[np.ndarray, ...], e: np.ndarray
                            ) -> tuple[np.ndarray, np.ndarray | None]:
    """``(We_0 + We_1, We_1)`` of ``We = W e`` (code and phase), ``(We_0, None)`` for code
    only, from the weights' ``info_terms``: what the gradient needs, without the (N, d) array."""
    if e.shape[1] == 1:
        return terms[0] * e[:, 0], None
    w00, w01, w10, w11 = terms
    e0, e1 = e[:, 0], e[:, 1]
    phase = w10 * e0 + w11 * e1
    return (w00 * e0 + w01 * e1) + phase, phase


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
