"""The gtsam reference backend: the same linearisation as whitened gtsam JacobianFactors.

Each measurement becomes one ``JacobianFactor`` on its epoch key (and ambiguity key) with its full
``d x d`` weight folded into the rows (``R' R = W``, unit noise), the priors and random walk become
JacobianFactors too, and gtsam's multifrontal elimination solves the graph with the layout's
ordering (or COLAMD for ``ordering: auto``). It is slower than CHOLMOD on the fixed pattern
(performance.md) and serves as the reference the fast path is tested against.
"""

from __future__ import annotations

import gtsam
import numpy as np

from bcead.core.assemble import LinearSystem, NormalEquations
from bcead.core.keys import ambiguity_key, constants_key, epoch_key


class GtsamBackend:
    """Linear solves by gtsam elimination of a GaussianFactorGraph."""

    name = "gtsam"

    def __init__(self, normal: NormalEquations, ordering: np.ndarray | None):
        self.normal = normal
        lay = normal.layout
        self._ekeys = [epoch_key(k) for k in range(lay.n_epochs)]
        self._akeys = [ambiguity_key(j) for j in range(lay.n_amb)]
        self._ckeys = [constants_key()] if lay.n_constants else []
        self._ordering = None if ordering is None else self._key_ordering(ordering)
        self._last: LinearSystem | None = None

    def _key_ordering(self, perm: np.ndarray) -> gtsam.Ordering:
        lay = self.normal.layout
        cut = lay.n_epochs * lay.n_state
        blocks = np.where(perm < cut, perm // lay.n_state,
                          np.minimum(lay.n_epochs + perm - cut, lay.n_epochs + lay.n_amb))
        _, first = np.unique(blocks, return_index=True)
        ordering = gtsam.Ordering()
        keys = self._ekeys + self._akeys + self._ckeys
        for block in blocks[np.sort(first)]:
            ordering.push_back(keys[int(block)])
        return ordering

    def graph(self, system: LinearSystem) -> gtsam.GaussianFactorGraph:
        """The whitened linear graph of ``system`` (delta variables, metres)."""
        lay, p = self.normal.layout, self.normal.priors
        n_s, dim = lay.n_state, lay.dim
        graph = gtsam.GaussianFactorGraph()
        R = np.transpose(np.linalg.cholesky(system.info), (0, 2, 1))
        RA = np.einsum("nab,nbj->naj", R, self.normal.design(system.H))
        b = -np.einsum("nab,nb->na", R, system.e)
        unit = gtsam.noiseModel.Unit.Create(dim)
        for i, k in enumerate(lay.epoch.tolist()):
            if dim == 2:
                graph.add(gtsam.JacobianFactor(self._ekeys[k], RA[i, :, :n_s],
                                               self._akeys[lay.amb[i]], RA[i, :, n_s:], b[i],
                                               unit))
            else:
                graph.add(gtsam.JacobianFactor(self._ekeys[k], RA[i], b[i], unit))
        states, amb = self.normal_split(system.x)
        unit_s = gtsam.noiseModel.Unit.Create(n_s)
        s0 = 1.0 / np.sqrt(p.var0)
        graph.add(gtsam.JacobianFactor(self._ekeys[0], np.diag(s0), -(states[0] - p.mean0) * s0,
                                       unit_s))
        self._add_motion(graph, states, system.x)
        unit_1 = gtsam.noiseModel.Unit.Create(1)
        sa = 1.0 / np.sqrt(p.amb_var)
        for j in range(lay.n_amb):
            graph.add(gtsam.JacobianFactor(self._akeys[j], np.array([[sa[j]]]),
                                           np.array([-(amb[j] - p.amb_mean[j]) * sa[j]]), unit_1))
        if system.lam:
            root = np.sqrt(system.lam)
            for key in self._ekeys:
                graph.add(gtsam.JacobianFactor(key, root * np.eye(n_s), np.zeros(n_s), unit_s))
            for key in self._akeys:
                graph.add(gtsam.JacobianFactor(key, np.array([[root]]), np.zeros(1), unit_1))
            for key in self._ckeys:
                n_c = lay.n_constants
                graph.add(gtsam.JacobianFactor(key, root * np.eye(n_c), np.zeros(n_c),
                                               gtsam.noiseModel.Unit.Create(n_c)))
        return graph

    def _add_motion(self, graph: gtsam.GaussianFactorGraph, states: np.ndarray,
                    x: np.ndarray) -> None:
        """One whitened factor per pair of consecutive epochs: the random walk of the states
        it governs and, under ``constant_velocity``, the white-noise-acceleration rows, under
        ``odometry`` the odometry factor's rows linearised at ``x`` (on the two epochs and the
        constants), and the constants' prior."""
        lay, p = self.normal.layout, self.normal.priors
        n_s = lay.n_state
        step = np.diff(states, axis=0)
        motion = p.motion
        odometry = motion if motion is not None and not motion.linear else None
        if odometry is not None:
            rows, rhs_odo = odometry.whitened(x)
            factor_of = {int(k): i for i, k in enumerate(odometry.first)}
            c0, n_c = lay.constant_col(lay.constants[0]), lay.n_constants
            root = 1.0 / np.sqrt(odometry.constant_var)
            graph.add(gtsam.JacobianFactor(self._ckeys[0], np.diag(root),
                                           -x[odometry.constants] * root,
                                           gtsam.noiseModel.Unit.Create(n_c)))
        elif motion is not None:
            root = motion.sqrt_information()
            r_p, r_v = motion.residual(states)
        for k in range(lay.n_epochs - 1):
            walk = np.flatnonzero(np.isfinite(p.rw_var[k]))
            s = 1.0 / np.sqrt(p.rw_var[k, walk])
            A0 = np.zeros((len(walk), n_s))
            A0[np.arange(len(walk)), walk] = -s
            blocks, rhs = [(A0, -A0)], [-step[k, walk] * s]
            if odometry is not None and k in factor_of:
                i = factor_of[k]
                index = odometry.index[i]
                J = np.zeros((rows.shape[1], 2 * n_s + n_c))   # epoch k, epoch k + 1, constants
                J[:, np.where(index >= c0, 2 * n_s + index - c0, index - k * n_s)] = rows[i]
                blocks.append((J[:, :n_s], J[:, n_s: 2 * n_s], J[:, 2 * n_s:]))
                rhs.append(rhs_odo[i])
            elif motion is not None and odometry is None:
                for axis in range(3):
                    # rows R [r_p, r_v] over (p, v) of epochs k and k + 1
                    J0, J1 = np.zeros((2, n_s)), np.zeros((2, n_s))
                    pa, va = motion.pos[axis], motion.vel[axis]
                    J0[0, pa], J0[0, va], J0[1, va] = -1.0, -motion.dt[k], -1.0
                    J1[0, pa], J1[1, va] = 1.0, 1.0
                    R = root[k]
                    blocks.append((R @ J0, R @ J1))
                    rhs.append(-R @ np.array([r_p[k, axis], r_v[k, axis]]))
            A = np.vstack([b[0] for b in blocks])
            B = np.vstack([b[1] for b in blocks])
            b = np.concatenate(rhs)
            unit = gtsam.noiseModel.Unit.Create(len(b))
            if len(blocks[-1]) == 3:     # an odometry factor: the constants are its third key
                C = np.vstack([np.zeros((len(walk), n_c)), blocks[-1][2]])
                graph.add(gtsam.JacobianFactor(self._ekeys[k], A, self._ekeys[k + 1], B,
                                               self._ckeys[0], C, b, unit))
            else:
                graph.add(gtsam.JacobianFactor(self._ekeys[k], A, self._ekeys[k + 1], B, b,
                                               unit))

    def normal_split(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        lay = self.normal.layout
        cut = lay.n_epochs * lay.n_state
        return x[:cut].reshape(lay.n_epochs, lay.n_state), x[cut: cut + lay.n_amb]

    def _eliminate(self, system: LinearSystem) -> np.ndarray:
        graph = self.graph(system)
        try:
            values = graph.optimize() if self._ordering is None else \
                graph.optimize(self._ordering)
        except RuntimeError as exc:  # gtsam's IndeterminantLinearSystemException
            raise ArithmeticError(str(exc)) from None
        parts = [values.at(key) for key in self._ekeys + self._akeys + self._ckeys]
        return np.concatenate(parts) if parts else np.zeros(0)

    def solve(self, system: LinearSystem) -> np.ndarray:
        """Step ``delta`` of the damped system, by gtsam elimination."""
        self._last = system
        return self._eliminate(system)

    def predicted_decrease(self, system: LinearSystem) -> float:
        """Cost decrease of one more step at ``system`` with the LAST Jacobian and weights."""
        last = self._last
        at = LinearSystem(last.H, system.e, last.info, system.x, last.lam)
        step = self._eliminate(at)
        return 0.5 * float(step @ self.normal.gradient(at))
