"""Linear backends and the Gauss-Newton / Levenberg-Marquardt loop shared by every estimator.

The ``sparse`` backend factors the fixed-pattern normal matrix with CHOLMOD (cvxopt): symbolic
analysis once per problem with the layout's ordering, numeric refactorisation per solve. The
``gtsam`` backend (:mod:`bcead.core.gtsam_backend`) eliminates the same linearisation as gtsam
JacobianFactors; both are interchangeable under :func:`gauss_newton`.

Convergence follows gtsam's ``checkConvergence`` (absolute or relative cost decrease below the
tolerances). With a fixed noise model the loop may stop one factorisation early: after an
undamped step it stops when the step changed no range's linearisation by more than
``solver.linearization_tol_m`` (``|dp|^2 / 2 r``; 0 for the linear paper model), or when one more
step, solved for the NEW gradient with the LAST factor, predicts a decrease below the
tolerances.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from cvxopt import cholmod, matrix, spmatrix

from bcead.core.assemble import LinearSystem, NormalEquations
from bcead.core.noise import NoiseModel, Weighting, gaussian_weighting
from bcead.core.settings import SolverSettings

log = logging.getLogger(__name__)

ROUNDING = 1e-11
"""A cost increase below this fraction of the cost is rounding: the solve has converged."""

Reweight = Callable[[np.ndarray], Weighting]
"""Maps the raw residual ``h(x) - z`` (N, d) to the weighting of that linearisation."""


class SparseBackend:
    """CHOLMOD on the fixed pattern; the symbolic analysis is reused for every factorisation."""

    name = "sparse"

    def __init__(self, normal: NormalEquations, ordering: np.ndarray | None):
        self.normal = normal
        self._A = spmatrix(1.0, matrix(normal.I), matrix(normal.J), (normal.n, normal.n))
        if not (np.array_equal(np.asarray(self._A.I).ravel(), normal.I)
                and np.array_equal(np.asarray(self._A.CCS[0]).ravel()[1:],
                                   np.cumsum(np.bincount(normal.J, minlength=normal.n)))):
            raise RuntimeError("cvxopt reordered the fixed sparsity pattern")
        self._perm = None if ordering is None else matrix(ordering.astype(np.int64))
        self._factor = None
        self._last: LinearSystem | None = None

    def factorize(self, values: np.ndarray) -> None:
        """Numeric factorisation of the matrix with CSC ``values`` (symbolic once)."""
        self._A.V = matrix(values)
        if self._factor is None:
            opts = {} if self._perm is None else {"p": self._perm}
            self._factor = cholmod.symbolic(self._A, **opts)
        cholmod.numeric(self._A, self._factor)

    def back_substitute(self, rhs: np.ndarray) -> np.ndarray:
        b = matrix(rhs)
        cholmod.solve(self._factor, b)
        return np.asarray(b).ravel()

    def solve(self, system: LinearSystem) -> np.ndarray:
        """Step ``delta`` of the damped normal equations; raises ArithmeticError if not SPD."""
        values, rhs = self.normal.assemble(system)
        self.factorize(values)
        self._last = system
        return self.back_substitute(rhs)

    def predicted_decrease(self, system: LinearSystem) -> float:
        """Cost decrease of one more step at ``system`` solved with the LAST factor."""
        last = self._last
        rhs = self.normal.gradient(LinearSystem(last.H, system.e, last.info, system.x))
        return 0.5 * float(self.back_substitute(rhs) @ rhs)


def make_backend(name: str, normal: NormalEquations, ordering: np.ndarray | None):
    """``sparse`` (CHOLMOD) or ``gtsam`` (JacobianFactor graph) linear backend."""
    if name == "gtsam":
        from bcead.core.gtsam_backend import GtsamBackend

        return GtsamBackend(normal, ordering)
    return SparseBackend(normal, ordering)


@dataclass
class Solution:
    """Result of one solve: state ``x``, raw residual ``r`` (N, d) and Jacobian ``H`` at ``x``,
    the final ``weighting``, total ``cost`` (measurements + priors) and its ``prior_cost``
    part, cost per accepted step, linearisation count."""

    x: np.ndarray
    r: np.ndarray
    H: np.ndarray
    weighting: Weighting
    cost: float
    costs: list = field(default_factory=list)
    linearizations: int = 0
    converged: bool = False
    prior_cost: float = float("nan")


def gauss_newton(model, normal: NormalEquations, backend, x0: np.ndarray, noise: NoiseModel,
                 settings: SolverSettings, reweight: Reweight | None = None,
                 linearization: tuple[np.ndarray, np.ndarray] | None = None,
                 prior: float | None = None) -> Solution:
    """Minimise the total cost from ``x0``; ``reweight`` (if given) re-weights every linearisation.

    Gauss-Newton steps; a step that raises the cost is retried with LM damping ``lam I``
    (``lambda_initial``, times ``lambda_factor``, up to ``lambda_max``), as gtsam's LM does.
    ``linearization``, ``prior``: the ``(H, r)`` and prior cost already known at ``x0`` (a warm
    start), not recomputed.
    """
    weigh = reweight or (lambda r: gaussian_weighting(noise, r))
    x = x0
    H, r = model.linearize(x) if linearization is None else linearization
    w = weigh(r)
    prior = normal.prior_cost(x) if prior is None else prior
    cost = w.cost + prior
    sol = Solution(x, r, H, w, cost, [cost], 1)
    lam, tol = 0.0, settings
    for _ in range(settings.max_iterations):
        system = LinearSystem(H, w.effective(r), w.info, x, lam)
        try:
            delta = backend.solve(system)
        except ArithmeticError:
            delta = None
        if delta is not None:
            x_new = x + delta
            H_new, r_new = model.linearize(x_new)
            w_new = weigh(r_new)
            prior_new = normal.prior_cost(x_new)
            cost_new = w_new.cost + prior_new
            sol.linearizations += 1
        if delta is None or not cost_new <= cost:
            if delta is not None and lam == 0.0 and cost_new - cost <= ROUNDING * abs(cost):
                sol.converged = True  # no decrease left at double precision
                break
            lam = settings.lambda_initial if lam == 0.0 else lam * settings.lambda_factor
            if lam > settings.lambda_max:
                log.warning("LM damping above %g: stopping with cost %.6g", settings.lambda_max,
                            cost)
                break
            continue
        decrease = cost - cost_new
        x, H, r, w, cost, prior, lam = x_new, H_new, r_new, w_new, cost_new, prior_new, 0.0
        sol.costs.append(cost)
        if decrease <= tol.absolute_tol or decrease <= tol.relative_tol * (cost + decrease):
            sol.converged = True
            break
        if reweight is None and lam == 0.0 and \
                model.linearization_error(delta) <= settings.linearization_tol_m:
            sol.converged = True  # the undamped step solved the (numerically) linear problem
            break
        if reweight is None:
            predicted = backend.predicted_decrease(LinearSystem(H, w.effective(r), w.info, x))
            if predicted <= tol.absolute_tol or predicted <= tol.relative_tol * cost:
                sol.converged = True
                break
    sol.x, sol.r, sol.H, sol.weighting, sol.cost, sol.prior_cost = x, r, H, w, cost, prior
    return sol
