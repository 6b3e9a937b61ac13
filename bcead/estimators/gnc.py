"""Graduated non-convexity (Yang, Antonante, Tzoumas, Carlone, RA-L 2020), as gtsam's
``GncOptimizer``: ``gnc-gm`` (Geman-McClure surrogate) and ``gnc-tls`` (truncated least squares).

Each measurement (its [code, phase] factor) has a GNC weight; the factors' error is gtsam's
``u2 = 0.5 e' W e`` under the a-priori model and the inlier threshold is
``barc2 = 0.5 chi2inv(gnc.inlier_probability, d)`` (gtsam's constructor default, p = 0.99). The
priors and the random walk are known inliers (never re-weighted). Outer iteration, starting from
the l2 solution (warm start; gtsam re-solves each weighted graph from the initial values):

1. weights from the residuals of the latest solve at the current ``mu``: GM
   ``w = (mu barc2 / (u2 + mu barc2))^2``; TLS (linear schedule) ``w = 1`` below
   ``mu / (mu + 1) barc2``, 0 above ``(mu + 1) / mu barc2``, else
   ``sqrt(barc2 mu (mu + 1) / u2) - mu``;
2. weighted least squares with those weights (the a-priori covariances divided by ``w``);
3. stop when the weighted cost changed by less than ``relative_cost_tol``, GM's ``mu`` reached
   1, or every TLS weight is within ``weights_tol`` of 0 or 1; else GM ``mu /= mu_step`` (not
   below 1), TLS ``mu *= mu_step``.

``mu`` starts where the surrogate is convex (Remark 5): GM ``max 2 u2 / barc2``, TLS
``min barc2 / (2 u2 - barc2)`` over the measurements with ``2 u2 > barc2`` (at least 1e-6); when no
residual exceeds the threshold (TLS), l2 is the answer. Weights are floored at
:data:`~bcead.estimators.m_estimators.MIN_WEIGHT`.
"""

from __future__ import annotations

import numpy as np
from scipy.stats import chi2

from bcead.core.base import RobustEstimator, Update
from bcead.core.noise import NoiseModel, mahalanobis2
from bcead.core.problem import Problem
from bcead.core.solve import Solution
from bcead.estimators.m_estimators import MIN_WEIGHT


def gnc_weights(loss: str, u2: np.ndarray, mu: float, barc2: float) -> np.ndarray:
    """GNC weights of the factor errors ``u2`` at ``mu`` (gtsam ``calculateWeights``)."""
    if loss == "gm":
        return (mu * barc2 / (u2 + mu * barc2)) ** 2
    lower, upper = mu / (mu + 1.0) * barc2, (mu + 1.0) / mu * barc2
    with np.errstate(divide="ignore"):
        middle = np.sqrt(barc2 * mu * (mu + 1.0) / u2) - mu
    w = np.where(u2 <= lower, 1.0, np.where(u2 >= upper, 0.0, middle))
    return np.clip(w, 0.0, 1.0)


def initial_mu(loss: str, u2: np.ndarray, barc2: float) -> float:
    """``mu`` at which the surrogate is convex (Remark 5; gtsam ``initializeMu``); <= 0: none."""
    if loss == "gm":
        return float(np.max(2.0 * u2 / barc2, initial=0.0))
    excess = 2.0 * u2 - barc2
    if not (excess > 0).any():
        return -1.0
    return max(float(np.min(barc2 / excess[excess > 0])), 1e-6)


class GNC(RobustEstimator):
    """l2, then GNC outer iterations of weighted least squares (settings ``gnc``)."""

    loss = "gm"
    source = "Yang, Antonante, Tzoumas, Carlone, RA-L 2020 (gtsam GncOptimizer)"

    def _next(self, problem: Problem, solution: Solution, iteration: int) -> Update | None:
        s = self.settings_.gnc
        apriori = problem.apriori
        u2 = 0.5 * mahalanobis2(solution.r + apriori.shift, apriori.information())
        if iteration == 0:
            self._barc2 = 0.5 * float(chi2.ppf(s.inlier_probability, problem.layout.dim))
            self._mu = initial_mu(self.loss, u2, self._barc2)
            if self._mu <= 0:
                return None
        else:
            if self._converged(solution.cost):
                return None
            self._mu = max(1.0, self._mu / s.mu_step) if self.loss == "gm" else \
                self._mu * s.mu_step
        if iteration >= s.max_iterations:
            return None
        self._prev_cost = solution.cost
        w = gnc_weights(self.loss, u2, self._mu, self._barc2)
        self._weights = w
        noise = NoiseModel(apriori.cov / np.maximum(w, MIN_WEIGHT)[:, None, None], apriori.shift)
        outlier = w < 0.5
        return Update(noise, labels=outlier.astype(np.int64),
                      info={"mu": self._mu, "barc2": self._barc2, "n_clusters": 2,
                            "counts": [int((~outlier).sum()), int(outlier.sum())]})

    def _converged(self, cost: float) -> bool:
        """gtsam ``checkConvergence`` after the solve with ``self._weights`` at ``self._mu``."""
        s = self.settings_.gnc
        if abs(cost - self._prev_cost) / max(self._prev_cost, 1e-7) < s.relative_cost_tol:
            return True
        if self.loss == "gm":
            return abs(self._mu - 1.0) < 1e-9
        w = self._weights
        return bool(np.all(np.abs(w - np.round(w)) <= s.weights_tol))


class GNCGM(GNC):
    name = "gnc-gm"
    family = "extended"
    description = "graduated non-convexity with the Geman-McClure surrogate, from l2"
    loss = "gm"


class GNCTLS(GNC):
    name = "gnc-tls"
    family = "extended"
    description = "graduated non-convexity with the truncated-least-squares surrogate, from l2"
    loss = "tls"
