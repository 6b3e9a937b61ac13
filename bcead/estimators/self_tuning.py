"""Self-tuning mixtures (Pfeifer and Protzel, ICRA 2019; libRSF): ``stmm`` and ``stsm``.

After every solve a Gaussian mixture WITH means is fitted by EM (:mod:`bcead.learn.em`) to the
code residuals ``h(x) - z`` (``self_tuning.observables: code``, as libRSF's pseudorange model; the
phase keeps its a-priori noise; ``all``: [code, phase] jointly), divided by the a-priori sigmas
(``self_tuning.domain: whitened``) or in metres. Its component count is chosen by BIC on the l2
residuals and then kept, each refit warm-starting EM from the previous mixture. As libRSF's
``removeOffset``, the dominant (largest-weight, line-of-sight) component's mean is subtracted
from every mean: the receiver clock absorbs a common offset, the other components keep their
bias relative to it (skewed NLOS errors). Each outer iteration is one generalised-EM step over
the mixture AND the state:

- E-step at the latest residuals: refit the mixture (EM), then
  ``stmm``, max-mixture (Olson and Agarwal 2013): each measurement takes its component of
  largest ``w_k N(e; m_k, S_k)``; ``stsm``, sum-mixture (libRSF's SumMix, Rosen et al. 2013):
  the quadratic EM surrogate of ``-log sum_k w_k N_k(e)``, information ``sum_k g_k S_k^-1`` and
  centre ``(sum g_k S_k^-1)^-1 sum g_k S_k^-1 m_k`` with the responsibilities ``g_k``;
- M-step: a weighted least-squares re-solve, warm-started, with that Gaussian noise model (the
  fast fixed-noise path of the solver; libRSF re-evaluates the mixture inside Ceres instead, a
  per-linearisation variant that converges to the same fixed points and costs 5-20 times more
  factorisations here).

Component k of measurement i in metres: ``S_ik = D_i S_k D_i``, ``m_ik = D_i m_k`` with ``D_i``
the a-priori sigmas (whitened domain) or 1. Iterations stop when the mixture NLL at the new
residuals falls by less than ``self_tuning.nll_tol`` per measurement, or after
``self_tuning.max_iterations``. Labels: the chosen (max-mixture) or most responsible
(sum-mixture) component, 0 = line of sight.
"""

from __future__ import annotations

from time import perf_counter

import numpy as np

from bcead.core.base import RobustEstimator, Update
from bcead.core.noise import NoiseModel, inverse_spd
from bcead.core.problem import Problem
from bcead.core.solve import Solution
from bcead.estimators.bce import summary
from bcead.learn.em import EMFit, component_log_density, fit_em, log_normaliser, select_em


def centred(fit: EMFit) -> EMFit:
    """Components sorted by weight (dominant first) with the dominant mean subtracted."""
    order = np.argsort(-fit.weights, kind="stable")
    means = fit.means[order] - fit.means[order[0]]
    return EMFit(fit.weights[order], means, fit.covariances[order], fit.mean_log_likelihood,
                 fit.n_iter, fit.bic)


def mixture_noise(fit: EMFit, r: np.ndarray, scale: np.ndarray, kind: str,
                  apriori: NoiseModel) -> tuple[NoiseModel, np.ndarray, float]:
    """The E-step at the residuals ``r`` (N, d): the Gaussian noise model of the next solve, the
    component of each measurement and the mixture NLL ``-sum log p(r)`` (up to the constant
    ``sum log det D``).

    ``kind='max'``: each measurement takes its component of largest ``w_k N_k``; ``'sum'``: the
    EM surrogate of the sum-mixture, information ``sum_k g_k S_k^-1`` and centre
    ``(sum g_k S_k^-1)^-1 sum g_k S_k^-1 m_k`` with the responsibilities ``g_k``. A mixture
    of fewer dimensions than ``r`` (code only) leaves the other observables at ``apriori``.
    """
    m = fit.means.shape[1]
    scale = scale[:, :m]
    z = r[:, :m] / scale
    log_p = component_log_density(z, fit.means, fit.covariances) + np.log(fit.weights)
    if kind == "max":
        label = np.argmax(log_p, axis=1)
        cov_z, centre = fit.covariances[label], fit.means[label]
        nll = -float(log_p.max(axis=1).sum())
    else:
        norm = log_normaliser(log_p)
        resp = np.exp(log_p - norm[:, None])
        label = np.argmax(resp, axis=1)
        info_k = inverse_spd(fit.covariances)
        cov_z = inverse_spd(np.einsum("nk,kij->nij", resp, info_k))
        centre = np.einsum("nij,nk,kjl,kl->ni", cov_z, resp, info_k, fit.means)
        nll = -float(norm.sum())
    cov, shift = apriori.cov.copy(), apriori.shift.copy()
    cov[:, :m, :m] = cov_z * scale[:, :, None] * scale[:, None, :]
    shift[:, :m] = -centre * scale
    return NoiseModel(cov, shift), label, nll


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
        self._scale = scale = problem.apriori.sigmas() if s.domain == "whitened" else \
            np.ones_like(solution.r)
        z = solution.r / scale
        if s.observables == "code":
            z = z[:, :1]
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
        noise, labels, _ = mixture_noise(fit, solution.r, scale, self.kind, problem.apriori)
        info = summary(fit.means, fit.covariances, np.bincount(labels, minlength=len(fit.weights)),
                       fit.weights)
        info.update(em_iterations=fit.n_iter, bic=fit.bic)
        return Update(noise, labels=labels, info=info, times=times)

    def _observe(self, solution: Solution, update: Update) -> None:
        """The mixture NLL at the new residuals (what the stopping rule compares)."""
        update.info["mixture_nll"] = mixture_noise(self._fit, solution.r, self._scale,
                                                   self.kind, self.problem_.apriori)[2]

    def _stop(self, history: list[dict]) -> bool:
        """The mixture NLL fell by less than ``nll_tol`` per measurement (not for the first
        mixture solve, whose cost is on another scale than l2's)."""
        if len(history) < 3:
            return False
        drop = history[-2]["mixture_nll"] - history[-1]["mixture_nll"]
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
