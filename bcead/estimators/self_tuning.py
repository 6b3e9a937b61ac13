"""Self-tuning mixtures ``stmm`` (max-mixture) and ``stsm`` (sum-mixture), in two variants.

After every solve a Gaussian mixture WITH means is fitted by EM (:mod:`bcead.learn.em`) to the
code residuals ``r = h(x) - z`` (``self_tuning.observables: code``, as libRSF's pseudorange
model; the phase keeps its a-priori noise; ``all``: [code, phase] jointly), its line-of-sight
component's mean is subtracted from every mean (the receiver clock absorbs a common offset, the
other components keep their bias relative to it: skewed NLOS errors), and the problem is
re-solved with the mixture as each measurement's error model, warm-started, until the mixture
NLL at the new residuals falls by less than ``self_tuning.nll_tol`` per measurement AND the
positions have settled (``solver.outer_step_tol_m``), or after ``self_tuning.max_iterations``.
``stmm`` uses the max-mixture (Olson and Agarwal 2013): each measurement takes its component of
largest ``w_k N(e; m_k, S_k)``; ``stsm`` the sum-mixture (libRSF's SumMix, Rosen et al. 2013)
through its EM surrogate, information ``sum_k g_k S_k^-1`` and centre
``(sum g_k S_k^-1)^-1 sum g_k S_k^-1 m_k`` with the responsibilities ``g_k``.

``self_tuning.variant: bcead`` (default), bcead's variant AFTER Pfeifer and Protzel (ICRA 2019),
not libRSF's method: the component count is chosen by BIC on the start residuals and then kept,
each refit warm-starting EM from the previous mixture; the residuals are divided by their
a-priori sigmas (``self_tuning.domain: whitened``, the configured elevation / C/N0 weighting
kept); the line of sight is the largest-weight component of the first fit, tracked through the
warm-started refits (re-chosen as the largest weight at every refit, two components of similar
weight swapped roles and the refits ran in a 10 m limit cycle on real data);
``self_tuning.min_variance`` is added to every component variance, in both variants (without it
the mixture likelihood is unbounded: a component collapses onto the ~4 measurements per epoch the
state fits exactly). The mixture is evaluated at every linearisation (``self_tuning.evaluate:
linearisation``) or, as bcead's variant did before, frozen inside each solve at the residuals of
the previous one (``solve``: one refit and re-solve is one generalised-EM step). The refits and
re-solves alternate to a fixed point; once their steps shrink steadily they jump to its limit
(:meth:`~bcead.core.base.RobustEstimator._outer_jump`).

``self_tuning.variant: librsf``, libRSF's own method (``applications/ICRA19_GNSS.cpp``
``TuneErrorModel``, run as a batch): ``self_tuning.librsf_components`` components (ICRA19_GNSS:
2; IV19_GNSS: 3 with EM, or up to 8 grown one per epoch with variational inference, not
reproduced here) RE-INITIALISED at every tuning, component k with mean 0, standard deviation
``10^(k+1)`` m and weight ``1/K``; the errors in METRES (libRSF's unweighted error, whatever
``domain`` says); the line of sight by libRSF's ``removeOffsetLegacy``: among the components
whose weight is at least ``min(largest weight, 0.2)`` the one of LOWEST mean in libRSF's
convention (libRSF stores minus the mean error), i.e. of the largest mean ``h(x) - z``: the least
delayed; and the mixture EVALUATED AT EVERY LINEARISATION (libRSF's Ceres factors evaluate it at
every residual evaluation; here a per-linearisation re-weighting, as the M-estimators'). libRSF
fits EM until the summed likelihood changes by less than 1e-5 relative (100 iterations at most);
here until ``self_tuning.em_tol``. libRSF is online (a 60 s window, one tuning per epoch): here
its tuning is iterated to a fixed point over the batch, which needs ``self_tuning.min_variance``
(in m^2) too: without it the delayed component collapsed to 1 mm and back in a 15-tuning cycle
on a synthetic NLOS drive.

Component k of measurement i in metres: ``S_ik = D_i S_k D_i``, ``m_ik = D_i m_k`` with ``D_i``
the a-priori sigmas (whitened domain) or 1. Labels: the chosen (max-mixture) or most responsible
(sum-mixture) component, 0 = line of sight.
"""

from __future__ import annotations

from time import perf_counter

import numpy as np

from bcead.core.base import RobustEstimator, Update
from bcead.core.noise import NoiseModel, Weighting, inverse_spd
from bcead.core.problem import Problem
from bcead.core.solve import Reweight, Solution
from bcead.estimators.bce import summary
from bcead.learn.em import EMFit, component_log_density, fit_em, log_normaliser, select_em

LIBRSF_MIN_LOS_WEIGHT = 0.2
"""libRSF ``removeOffsetLegacy``: a line-of-sight candidate needs at least this weight (or the
largest weight, if smaller)."""
LIBRSF_BASE_STD_M = 10.0
"""libRSF's EM start: component k has standard deviation ``10^k`` times this, m."""


def centred(fit: EMFit, los: int | None = None) -> EMFit:
    """Components sorted with the line-of-sight one first (``los``; default the largest
    weight), then by weight, with its mean subtracted from every mean."""
    los = int(np.argmax(fit.weights)) if los is None else los
    rest = [k for k in np.argsort(-fit.weights, kind="stable") if k != los]
    order = np.array([los, *rest])
    means = fit.means[order] - fit.means[los]
    return EMFit(fit.weights[order], means, fit.covariances[order], fit.mean_log_likelihood,
                 fit.n_iter, fit.bic)


def librsf_line_of_sight(fit: EMFit) -> int:
    """libRSF ``removeOffsetLegacy``: of the components weighing at least
    ``min(largest weight, 0.2)``, the one with the largest mean residual ``h(x) - z`` (libRSF's
    lowest stored mean, which is minus the mean error: the least delayed)."""
    eligible = fit.weights >= min(fit.weights.max(), LIBRSF_MIN_LOS_WEIGHT)
    mean = np.where(eligible, fit.means[:, 0], -np.inf)
    return int(np.argmax(mean))


def librsf_start(d: int, n_components: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """libRSF's EM start: zero means, standard deviations ``10^(k+1)`` m, weights ``1/K``."""
    std = LIBRSF_BASE_STD_M * 10.0 ** np.arange(n_components, dtype=float)
    return (np.full(n_components, 1.0 / n_components), np.zeros((n_components, d)),
            std[:, None, None] ** 2 * np.eye(d)[None])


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


def mixture_reweighting(fit: EMFit, scale: np.ndarray, kind: str, apriori: NoiseModel
                        ) -> Reweight:
    """The mixture evaluated at every linearisation: :func:`mixture_noise` at its residuals;
    the cost is the mixture NLL (plus the Gaussian cost of the observables it does not
    model), so the solve minimises the max- or sum-mixture itself."""
    m = fit.means.shape[1]

    def weigh(r: np.ndarray) -> Weighting:
        noise, label, nll = mixture_noise(fit, r, scale, kind, apriori)
        cost = nll + float(np.log(scale[:, :m]).sum())
        if r.shape[1] > m:
            e = (r + apriori.shift)[:, m:]
            cost += 0.5 * float(np.sum(e * e * np.einsum("nii->ni", apriori.info)[:, m:]))
        return Weighting(noise.info, noise.shift, cost, {"component": label})

    return weigh


class SelfTuning(RobustEstimator):
    """l2, then EM mixture refits alternating with mixture solves (settings ``self_tuning``)."""

    kind = "max"
    outer_loop = True
    outer_extrapolate = True
    source = ("after Pfeifer and Protzel, ICRA 2019 (libRSF self-tuning mixtures; "
              "self_tuning.variant: librsf is libRSF's method); BIC: Schwarz, Ann. Stat. 1978")

    def _next(self, problem: Problem, solution: Solution, iteration: int) -> Update | None:
        s = self.settings_.self_tuning
        if iteration >= s.max_iterations:
            return None
        t0 = perf_counter()
        librsf = s.variant == "librsf"
        whitened = s.domain == "whitened" and not librsf
        self._scale = scale = problem.apriori.sigmas() if whitened else \
            np.ones_like(solution.r)
        z = solution.r / scale
        if s.observables == "code":
            z = z[:, :1]
        times = {"residuals": perf_counter() - t0}
        t1 = perf_counter()
        fit = self._fit(z, iteration)
        times["clustering"] = perf_counter() - t1
        noise, labels, _ = mixture_noise(fit, solution.r, scale, self.kind, problem.apriori)
        info = summary(fit.means, fit.covariances, np.bincount(labels, minlength=len(fit.weights)),
                       fit.weights)
        info.update(em_iterations=fit.n_iter, bic=fit.bic)
        every = librsf or s.evaluate == "linearisation"
        reweight = mixture_reweighting(fit, scale, self.kind, problem.apriori) if every \
            else None
        return Update(noise, reweight=reweight, labels=labels, info=info, times=times)

    def _fit(self, z: np.ndarray, iteration: int) -> EMFit:
        """The centred mixture of the residuals ``z`` (see the module docstring), kept as the
        current one."""
        self._mixture, self._offset = self._tuned(z, iteration == 0)
        return self._mixture

    def _tuned(self, z: np.ndarray, first: bool) -> tuple[EMFit, np.ndarray]:
        """``(centred mixture, offset removed)`` of the residuals ``z``: libRSF's fresh start,
        or bcead's BIC choice (first) and warm start from the current mixture."""
        s = self.settings_.self_tuning
        options = {"tol": s.em_tol, "max_iter": s.em_max_iterations,
                   "min_variance": s.min_variance}
        if s.variant == "librsf":
            fit = fit_em(z, *librsf_start(z.shape[1], s.librsf_components), **options)
            los = librsf_line_of_sight(fit)
        elif first:
            fit = select_em(z, s.max_components, init_scale=s.init_scale, **options)
            los = int(np.argmax(fit.weights))
        else:
            prev = self._mixture
            fit = fit_em(z, prev.weights, prev.means + self._offset, prev.covariances,
                         **options)
            los = 0   # the warm start keeps the components' order: the same line of sight
        return centred(fit, los), fit.means[los]

    def _observe(self, solution: Solution, update: Update) -> None:
        """The mixture NLL at the new residuals (what the stopping rule compares) and, when the
        mixture was evaluated at every linearisation, the final components."""
        _, labels, nll = mixture_noise(self._mixture, solution.r, self._scale, self.kind,
                                       self.problem_.apriori)
        update.info["mixture_nll"] = nll
        if update.reweight is not None:
            update.labels = labels
            update.info["counts"] = np.bincount(labels, minlength=len(self._mixture.weights)
                                                ).tolist()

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
    description = ("self-tuning max-mixture after Pfeifer and Protzel: an EM-fitted Gaussian "
                   "mixture with means of the residuals, refitted between solves")
    kind = "max"


class STSM(SelfTuning):
    name = "stsm"
    family = "extended"
    description = ("self-tuning sum-mixture after Pfeifer and Protzel: an EM-fitted Gaussian "
                   "mixture with means, solved by EM re-weighting")
    kind = "sum"
