"""Graduated non-convexity (Yang, Antonante, Tzoumas, Carlone, RA-L 2020), as gtsam's
``GncOptimizer``: ``gnc-gm`` (Geman-McClure surrogate) and ``gnc-tls`` (truncated least squares).

Each measurement (its [code, phase] factor) has a GNC weight; the factors' error is gtsam's
``u2 = 0.5 e' W e`` under the a-priori model and the inlier threshold is
``barc2 = 0.5 chi2inv(gnc.inlier_probability, d)`` (gtsam's constructor default, p = 0.99). The
priors and the random walk are known inliers (never re-weighted). Outer iteration, starting from
the start solution (``start``: l2 or the single point positions; warm start, where gtsam
re-solves each weighted graph from the initial values):

1. weights from the residuals of the latest solve at the current ``mu``: GM
   ``w = (mu barc2 / (u2 + mu barc2))^2``; TLS (linear schedule) ``w = 1`` below
   ``mu / (mu + 1) barc2``, 0 above ``(mu + 1) / mu barc2``, else
   ``sqrt(barc2 mu (mu + 1) / u2) - mu``;
2. weighted least squares with those weights (the a-priori covariances divided by ``w``);
3. gtsam's stop (``gnc.converge: false``): the weighted cost changed by less than
   ``relative_cost_tol``, GM's ``mu`` reached 1, or every TLS weight is within ``weights_tol`` of
   0 or 1; else GM ``mu /= mu_step`` (not below 1), TLS ``mu *= mu_step``.

gtsam's stop leaves GM at the solve whose weights came from the residuals of the previous ``mu``
(not a minimum of the Geman-McClure cost), and either loss wherever the cost change first fell
below its tolerance. ``gnc.converge: true`` (default) goes on to the fixed point: GM runs its
schedule down to ``mu = 1`` (a small cost change does not stop it) and then solves the surrogate
at ``mu = 1`` to its minimum, re-weighting at every linearisation (the IRLS of
:mod:`bcead.core.solve`, converged in position); TLS stops on gtsam's rules only once the
positions have settled (``solver.outer_step_tol_m``).

``mu`` starts where the surrogate is convex (Remark 5): GM ``max 2 u2 / barc2``, TLS
``min barc2 / (2 u2 - barc2)`` over the factors with ``2 u2 > barc2`` (at least 1e-6); when no
residual exceeds the threshold (TLS), the start is the answer. ``gnc.mu0``: ``start`` takes the
measurements' ``u2`` at the start solution; ``gtsam`` as gtsam's ``initializeMu``: EVERY factor
(the measurements, the priors, the random walk and motion factors, each with its own
``barc2`` of its dimension) at the initial values, the state the l2 solve starts from. Weights
are floored at :data:`~bcead.estimators.m_estimators.MIN_WEIGHT`.
"""

from __future__ import annotations

import numpy as np

from bcead.core.base import RobustEstimator, Update
from bcead.core.noise import NoiseModel, Weighting, mahalanobis2
from bcead.core.problem import Problem
from bcead.core.solve import Reweight, Solution
from bcead.estimators.m_estimators import MIN_WEIGHT
from bcead.quantiles import chi2_ppf


def gnc_weights(loss: str, u2: np.ndarray, mu: float, barc2: float) -> np.ndarray:
    """GNC weights of the factor errors ``u2`` at ``mu`` (gtsam ``calculateWeights``)."""
    if loss == "gm":
        return (mu * barc2 / (u2 + mu * barc2)) ** 2
    lower, upper = mu / (mu + 1.0) * barc2, (mu + 1.0) / mu * barc2
    with np.errstate(divide="ignore"):
        middle = np.sqrt(barc2 * mu * (mu + 1.0) / u2) - mu
    w = np.where(u2 <= lower, 1.0, np.where(u2 >= upper, 0.0, middle))
    return np.clip(w, 0.0, 1.0)


def gm_surrogate(u2: np.ndarray, mu: float, barc2: float) -> tuple[np.ndarray, np.ndarray]:
    """Weight and loss of the GM surrogate at ``mu`` as functions of the factor error ``u2``:
    ``rho = c2 u2 / (c2 + u2)`` with ``c2 = mu barc2``, whose derivative in ``u2`` is the GNC
    weight (so re-weighting at every linearisation minimises ``sum rho``)."""
    c2 = mu * barc2
    return (c2 / (u2 + c2)) ** 2, c2 * u2 / (c2 + u2)


def gm_reweighting(noise: NoiseModel, mu: float, barc2: float) -> Reweight:
    """Per-linearisation weighting of ``noise`` with the GM surrogate at ``mu``."""
    info0 = noise.information()

    def weigh(r: np.ndarray) -> Weighting:
        u2 = 0.5 * mahalanobis2(r + noise.shift, info0)
        w, loss = gm_surrogate(u2, mu, barc2)
        w = np.maximum(w, MIN_WEIGHT)
        return Weighting(info0 * w[:, None, None], noise.shift, float(loss.sum()),
                         {"gnc_weight": w})

    return weigh


def initial_mu(loss: str, u2: np.ndarray, barc2: float | np.ndarray) -> float:
    """``mu`` at which the surrogate is convex (Remark 5; gtsam ``initializeMu``) from the
    factor errors ``u2`` and their thresholds ``barc2``; <= 0: none."""
    barc2 = np.broadcast_to(barc2, u2.shape)
    if loss == "gm":
        return float(np.max(2.0 * u2 / barc2, initial=0.0))
    excess = 2.0 * u2 - barc2
    if not (excess > 0).any():
        return -1.0
    return max(float(np.min(barc2[excess > 0] / excess[excess > 0])), 1e-6)


def prior_factor_errors(problem: Problem, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(u2, dim)`` of every prior, random-walk and motion factor at ``x``, as gtsam's
    graph of the same problem holds them (``u2 = 0.5 r' Q^-1 r``): the first epoch's position
    one 3-D factor, each other state a 1-D one; per step the position random walk 3-D, every
    other random walk 1-D, the constant-velocity factor 6-D (three axes' ``[p, v]``); each
    ambiguity prior 1-D. Factors of infinite variance do not exist."""
    lay, p = problem.layout, problem.model.priors
    states, amb = problem.model.split(x)
    errors, dims = [], []

    def add(terms: np.ndarray, dim: int) -> None:
        errors.append(0.5 * terms)
        dims.append(np.full(len(terms), dim))

    def split_blocks(d2: np.ndarray, var: np.ndarray) -> None:
        """Whitened squares ``d2`` (rows, n_state) with variances ``var``: position 3-D."""
        finite = np.isfinite(var)
        if finite[..., :3].all():
            add(d2[:, :3].sum(axis=1), 3)
        for col in range(3, lay.n_state):
            if finite[..., col].all():
                add(d2[:, col], 1)

    split_blocks(((states[0] - p.mean0) ** 2 / p.var0)[None, :], p.var0)
    if lay.n_epochs > 1:
        step = np.diff(states, axis=0)
        split_blocks(step**2 / p.rw_var, p.rw_var)
    if p.motion is not None:
        a, b, c = p.motion.information()
        rp, rv = p.motion.residual(states)
        add(np.sum(a[:, None] * rp**2 + 2.0 * b[:, None] * rp * rv + c[:, None] * rv**2,
                   axis=1), 6)
    if lay.n_amb:
        add((amb - p.amb_mean) ** 2 / p.amb_var, 1)
    return np.concatenate(errors), np.concatenate(dims)


class GNC(RobustEstimator):
    """l2, then GNC outer iterations of weighted least squares (settings ``gnc``)."""

    loss = "gm"
    outer_loop = True
    source = "Yang, Antonante, Tzoumas, Carlone, RA-L 2020 (gtsam GncOptimizer)"

    def _next(self, problem: Problem, solution: Solution, iteration: int) -> Update | None:
        s = self.settings_.gnc
        apriori = problem.apriori
        u2 = 0.5 * mahalanobis2(solution.r + apriori.shift, apriori.information())
        if iteration == 0:
            self._barc2 = 0.5 * float(chi2_ppf(s.inlier_probability, problem.layout.dim))
            self._mu = self._initial_mu(problem, u2)
            self._final = False
            if self._mu <= 0:
                return None
        else:
            if self._final or self._converged(solution.cost):
                return None
            self._mu = max(1.0, self._mu / s.mu_step) if self.loss == "gm" else \
                self._mu * s.mu_step
        if iteration >= s.max_iterations:
            return None
        self._prev_cost = solution.cost
        info = {"mu": self._mu, "barc2": self._barc2, "n_clusters": 2}
        if self.loss == "gm" and s.converge and self._mu == 1.0:
            self._final = True
            return Update(apriori, reweight=gm_reweighting(apriori, 1.0, self._barc2),
                          info={**info, "final": True})
        w = gnc_weights(self.loss, u2, self._mu, self._barc2)
        self._weights = w
        noise = NoiseModel(apriori.cov / np.maximum(w, MIN_WEIGHT)[:, None, None], apriori.shift)
        outlier = w < 0.5
        return Update(noise, labels=outlier.astype(np.int64),
                      info={**info, "counts": [int((~outlier).sum()), int(outlier.sum())]})

    def _initial_mu(self, problem: Problem, u2: np.ndarray) -> float:
        """``mu0`` (``gnc.mu0``): the measurements at the start solution, or gtsam's: every
        factor at the initial values."""
        if self.settings_.gnc.mu0 == "start":
            return initial_mu(self.loss, u2, self._barc2)
        x0 = problem.initial_state()
        at_start = problem.evaluate(x0, problem.apriori)
        apriori = problem.apriori
        u2 = 0.5 * mahalanobis2(at_start.r + apriori.shift, apriori.information())
        prior_u2, dims = prior_factor_errors(problem, x0)
        p = self.settings_.gnc.inlier_probability
        thresholds = {int(d): 0.5 * float(chi2_ppf(p, int(d))) for d in np.unique(dims)}
        barc2 = np.r_[np.full(len(u2), self._barc2), [thresholds[int(d)] for d in dims]]
        return initial_mu(self.loss, np.r_[u2, prior_u2], barc2)

    def _observe(self, solution: Solution, update: Update) -> None:
        """The final GM solve's weights (it re-weighted at every linearisation)."""
        if not update.info.get("final"):
            return
        w = solution.weighting.extra["gnc_weight"]
        self._weights = w
        outlier = w < 0.5
        update.labels = outlier.astype(np.int64)
        update.info["counts"] = [int((~outlier).sum()), int(outlier.sum())]

    def _converged(self, cost: float) -> bool:
        """gtsam ``checkConvergence`` after the solve with ``self._weights`` at ``self._mu``;
        with ``gnc.converge`` GM goes on to ``mu = 1`` and TLS until the positions settle."""
        s = self.settings_.gnc
        if s.converge and self.loss == "gm":
            return False
        settled = not s.converge or self._settled()
        if abs(cost - self._prev_cost) / max(self._prev_cost, 1e-7) < s.relative_cost_tol:
            return settled
        if self.loss == "gm":
            return abs(self._mu - 1.0) < 1e-9
        w = self._weights
        return settled and bool(np.all(np.abs(w - np.round(w)) <= s.weights_tol))

    def _outer_converged(self) -> bool:
        """GM's final solve converged by itself; TLS settled."""
        s = self.settings_.gnc
        if self.loss == "gm" and s.converge:
            return self._final
        return super()._outer_converged()


class GNCGM(GNC):
    name = "gnc-gm"
    family = "extended"
    description = ("graduated non-convexity with the Geman-McClure surrogate, solved to the "
                   "minimum at mu = 1")
    loss = "gm"


class GNCTLS(GNC):
    name = "gnc-tls"
    family = "extended"
    description = "graduated non-convexity with the truncated-least-squares surrogate"
    loss = "tls"
