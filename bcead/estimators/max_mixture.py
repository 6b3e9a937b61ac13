"""MM: max-mixtures (Olson & Agarwal 2013) with a STATIC two-component model per measurement.

Components: the inlier ``N(0, S)`` with weight ``1 - null_weight`` and the null hypothesis
``N(0, S / w)`` with weight ``null_weight`` (``w = mm.null_scale``, authors' ``--mixWeight``
1e-6). At every linearisation each measurement takes the component of larger weighted Gaussian
density, log-det term included, and the step minimises ``sum min_k -log(w_k N_k)``.

``mm.null_hypothesis: authors`` reproduces their GNSSMaxMix ([BCE] examples/test_gnss_maxmix.cpp):
its "likelihood" ``det^-1/2 m^-1/2`` makes the null lose for every residual, so the null is never
selected and MM is an l2 solve with the inlier weights (``mm.inlier: unweighted`` = their
constant ``diag(6.25, 0.0039)``). Labels in ``measurements_``: 0 inlier, 1 null.
"""

from __future__ import annotations

import numpy as np

from bcead.core.base import RobustEstimator, Update
from bcead.core.noise import NoiseModel, Weighting, logdet, mahalanobis2, unweighted_noise
from bcead.core.problem import Problem
from bcead.core.solve import Reweight, Solution


def max_mixture_reweighting(inlier: NoiseModel, null_scale: float, null_weight: float,
                            never_null: bool = False) -> Reweight:
    """Per-linearisation choice between the inlier and the inflated null component."""
    info_in = inlier.information()
    dim = info_in.shape[1]
    ld_in = logdet(inlier.cov)
    ld_null = ld_in - dim * np.log(null_scale)
    with np.errstate(divide="ignore"):
        log_w_in, log_w_null = np.log1p(-null_weight), np.log(null_weight)
    norm_in = 0.5 * ld_in - log_w_in

    def weigh(r: np.ndarray) -> Weighting:
        e = r + inlier.shift
        m_in = mahalanobis2(e, info_in)
        nll_in = 0.5 * m_in + norm_in
        nll_null = 0.5 * null_scale * m_in + 0.5 * ld_null - log_w_null
        null = nll_null < nll_in
        chosen = np.zeros_like(null) if never_null else null
        info = np.where(chosen[:, None, None], info_in * null_scale, info_in)
        cost = float(np.sum(np.where(chosen, nll_null, nll_in) - norm_in))
        return Weighting(info, inlier.shift, cost, {"null": chosen, "null_density": null})

    return weigh


class MaxMixture(RobustEstimator):
    """l2, then one max-mixture solve (warm-started unless ``mm.warm_start`` is False)."""

    name = "mm"
    family = "paper"
    description = "max-mixture of an inlier and a 1e6-inflated null hypothesis per measurement"
    source = "Olson and Agarwal, IJRR 2013"

    def _next(self, problem: Problem, solution: Solution, iteration: int) -> Update | None:
        if iteration > 0:
            return None
        s = self.settings_.mm
        inlier = problem.apriori if s.inlier == "apriori" else \
            unweighted_noise(self.settings_.noise, problem.layout.n_meas, problem.layout.dim,
                             problem.model.noise_factors)
        weigh = max_mixture_reweighting(inlier, s.null_scale, s.null_weight,
                                        never_null=s.null_hypothesis == "authors")
        start = None if s.warm_start else problem.initial_state()
        return Update(inlier, reweight=weigh, start=start,
                      info={"null_hypothesis": s.null_hypothesis})

    def _observe(self, solution: Solution, update: Update) -> None:
        null = solution.weighting.extra["null"]
        update.labels = null.astype(np.int64)
        update.info.update(n_clusters=2, counts=[int((~null).sum()), int(null.sum())],
                           null_by_density=int(solution.weighting.extra["null_density"].sum()))
