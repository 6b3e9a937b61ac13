"""Self-tuning mixtures (Pfeifer and Protzel, ICRA 2019; libRSF): ``stmm`` and ``stsm``.

After every solve a Gaussian mixture WITH means is fitted by EM (:mod:`bcead.learn.em`) to the
residuals ``h(x) - z`` (divided by the a-priori sigmas, ``self_tuning.domain: whitened``, or in
metres); its component count is chosen by BIC on the l2 residuals and then kept, each refit
warm-starting EM from the previous mixture. As libRSF's ``removeOffset``, the mean of the
dominant (largest-weight, line-of-sight) component is subtracted from every mean: the receiver
clock absorbs a common offset, the other components keep their bias relative to it (skewed NLOS
errors). The problem is then re-solved, warm-started, with the mixture as error model:

- ``stmm``, max-mixture (Olson and Agarwal 2013): at every linearisation each measurement takes
  the component of largest ``w_k N(e; m_k, S_k)``; the cost is ``sum min_k -log(w_k N_k)``;
- ``stsm``, sum-mixture (libRSF's SumMix, Rosen et al. 2013): the cost is
  ``-sum log sum_k w_k N_k(e)``, minimised by EM re-weighting at every linearisation: with the
  responsibilities ``g_k`` the quadratic surrogate has information ``sum g_k S_k^-1`` and centre
  ``(sum g_k S_k^-1)^-1 sum g_k S_k^-1 m_k``.

Component k of measurement i in metres: ``S_ik = D_i S_k D_i``, ``m_ik = D_i m_k`` with ``D_i``
the a-priori sigmas (whitened domain) or 1. Refit -> re-solve repeats until the mixture NLL falls
by less than ``self_tuning.nll_tol`` per measurement or ``self_tuning.max_iterations``. Labels:
the chosen (max-mixture) or most responsible (sum-mixture) component, 0 = line of sight.
"""

from __future__ import annotations

from time import perf_counter

import numpy as np
from scipy.special import logsumexp

from bcead.core.base import RobustEstimator, Update
from bcead.core.noise import Weighting, inverse_spd
from bcead.core.problem import Problem
from bcead.core.solve import Reweight, Solution
from bcead.estimators.bce import summary
from bcead.learn.em import EMFit, component_log_density, fit_em, select_em


def centred(fit: EMFit) -> EMFit:
    """Components sorted by weight (dominant first) with the dominant mean subtracted."""
    order = np.argsort(-fit.weights, kind="stable")
    means = fit.means[order] - fit.means[order[0]]
    return EMFit(fit.weights[order], means, fit.covariances[order], fit.mean_log_likelihood,
                 fit.n_iter, fit.bic)


def mixture_reweighting(fit: EMFit, scale: np.ndarray, kind: str) -> Reweight:
    """Per-linearisation max-mixture (``kind='max'``) or sum-mixture (``'sum'``) weighting of
    the residuals ``r`` (N, d) with the mixture ``fit`` over ``r / scale``."""
    info_k = inverse_spd(fit.covariances)                      # (K, d, d) whitened
    log_w = np.log(fit.weights)
    inv_scale = 1.0 / scale

    def weigh(r: np.ndarray) -> Weighting:
        z = r * inv_scale
        log_p = component_log_density(z, fit.means, fit.covariances) + log_w   # (N, K)
        if kind == "max":
            label = np.argmax(log_p, axis=1)
            info_z, centre = info_k[label], fit.means[label]
            cost = -float(log_p[np.arange(len(z)), label].sum())
        else:
            norm = logsumexp(log_p, axis=1)
            resp = np.exp(log_p - norm[:, None])
            label = np.argmax(resp, axis=1)
            info_z = np.einsum("nk,kij->nij", resp, info_k)
            pull = np.einsum("nk,kij,kj->ni", resp, info_k, fit.means)
            centre = np.einsum("nij,nj->ni", inverse_spd(info_z), pull)
            cost = -float(norm.sum())
        info = info_z * inv_scale[:, :, None] * inv_scale[:, None, :]
        return Weighting(info, -centre * scale, cost, {"component": label})

    return weigh


class SelfTuning(RobustEstimator):
    """l2, then EM mixture refits alternating with mixture solves (settings ``self_tuning``)."""

    kind = "max"
    source = ("Pfeifer and Protzel, ICRA 2019 (libRSF self-tuning mixtures); BIC: Schwarz, "
              "Ann. Stat. 1978")

    def _next(self, problem: Problem, solution: Solution, iteration: int) -> Update | None:
        s = self.settings_.self_tuning
        if iteration >= s.max_iterations:
            return None
        t0 = perf_counter()
        scale = problem.apriori.sigmas() if s.domain == "whitened" else \
            np.ones_like(solution.r)
        z = solution.r / scale
        times = {"residuals": perf_counter() - t0}
        t1 = perf_counter()
        options = {"tol": s.em_tol, "max_iter": s.em_max_iterations,
                   "min_variance": s.min_variance}
        if iteration == 0:
            fit = select_em(z, s.max_components, init_scale=s.init_scale, **options)
        else:
            prev = self._fit
            fit = fit_em(z, prev.weights, prev.means + self._offset, prev.covariances,
                         **options)
        times["clustering"] = perf_counter() - t1
        self._offset = fit.means[np.argmax(fit.weights)]
        self._fit = fit = centred(fit)
        info = summary(fit.means, fit.covariances, fit.weights * len(z), fit.weights)
        info.update(em_iterations=fit.n_iter, bic=fit.bic)
        return Update(problem.apriori, reweight=mixture_reweighting(fit, scale, self.kind),
                      info=info, times=times)

    def _observe(self, solution: Solution, update: Update) -> None:
        update.labels = solution.weighting.extra["component"].astype(np.int64)
        update.info["counts"] = np.bincount(update.labels,
                                            minlength=self._fit.n_components).tolist()

    def _stop(self, history: list[dict]) -> bool:
        """The mixture NLL fell by less than ``nll_tol`` per measurement (not for the first
        mixture solve, whose cost is on another scale than l2's)."""
        if len(history) < 3:
            return False
        drop = history[-2]["cost"] - history[-1]["cost"]
        return drop <= self.settings_.self_tuning.nll_tol * self.problem_.layout.n_meas


class STMM(SelfTuning):
    name = "stmm"
    family = "extended"
    description = ("self-tuning max-mixture: EM-fitted Gaussian mixture with means of the "
                   "residuals, refitted between solves")
    kind = "max"


class STSM(SelfTuning):
    name = "stsm"
    family = "extended"
    description = ("self-tuning sum-mixture: EM-fitted Gaussian mixture with means, solved by "
                   "EM re-weighting")
    kind = "sum"
