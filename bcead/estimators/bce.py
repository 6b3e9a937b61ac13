"""BCE: batch covariance estimation (Watson et al., TAES 2019; [BCE] examples/test_gnss_bce.cpp).

After every solve the residuals ``[rho, Phi]`` (``[rho]`` without phase) are clustered with the
variational DP-GMM (:func:`bcead.learn.vdp.fit_vdp`, or scikit-learn's with
``bce.clustering: sklearn``); each measurement gets its cluster's FULL covariance (range-phase
correlation included) and mean offset, and the problem is re-solved warm-started, until the cost
stops decreasing (``bce.stopping``) or ``bce.max_iterations``. The clustering settings are
``bce.vdp``: kd-tree-accelerated by default, libcluster pass for pass under the ``authors`` preset.

Mean sign (``bce.mean_sign``), with the residual ``r = h(x) - z`` and cluster mean ``mu``:

- ``correct``: the measurement becomes ``z + mu`` (residual ``r - mu``, centred); the clustered
  data are always the raw residuals, so ``mu`` is the absolute bias of the group.
- ``authors``: the measurement becomes ``z - mu`` (residual ``r + mu``: the bias doubles) and the
  clustered data are the residuals of the shifted factors, ``r_raw + mu_previous``, as their code
  does (the outlier means grow across iterations, 4.5).
"""

from __future__ import annotations

from time import perf_counter

import numpy as np

from bcead.core.base import RobustEstimator, Update
from bcead.core.noise import NoiseModel
from bcead.core.problem import Problem
from bcead.core.solve import Solution
from bcead.learn.settings import VDPSettings
from bcead.timing import stage


def stratified_rows(strata: np.ndarray, n_max: int) -> np.ndarray:
    """At most about ``n_max`` row indices: every k-th row of each stratum (e.g. satellite) in
    row order (k = ceil(N / n_max), the same for all), ascending; all rows when N <= n_max."""
    n = len(strata)
    step = -(-n // int(n_max))
    if step <= 1:
        return np.arange(n)
    _, which = np.unique(np.asarray(strata).astype(str), return_inverse=True)
    order = np.lexsort((np.arange(n), which))  # by stratum, then row
    rank = np.arange(n) - np.searchsorted(which[order], which[order])  # position in stratum
    return np.sort(order[rank % step == 0])


def fit_rows(n: int, backend: str, v: VDPSettings, strata: np.ndarray | None = None
             ) -> np.ndarray | None:
    """The rows the model is fit on: :func:`stratified_rows` of ``strata`` (or of the row
    order) when the 'vdp' backend has more than ``v.max_samples`` rows, else None (all)."""
    if backend != "vdp" or v.max_samples is None or n <= v.max_samples:
        return None
    return stratified_rows(np.zeros(n) if strata is None else strata, v.max_samples)


def cluster(data: np.ndarray, backend: str, v: VDPSettings, seed: int, previous=None,
            rows: np.ndarray | None = None):
    """Fit the DP-GMM ``backend`` ('vdp' / 'sklearn') with settings ``v`` to ``data`` (N, D);
    returns a :class:`bcead.learn.MixtureFit`. ``previous``: the fit of the previous robust
    iteration, the start of this one under ``v.warm_start``; ``rows``: fit the 'vdp' model on
    these rows only (:func:`fit_rows`) and assign every row by one E-step."""
    from bcead.learn import fit_sklearn, fit_vdp

    priors = {"alpha": v.alpha, "beta0": v.beta0, "nu0": v.nu0, "w0_inv_scale": v.w0_inv_scale}
    if backend == "sklearn":
        return fit_sklearn(data, n_components=v.n_components, random_state=seed, **priors)
    return fit_vdp(data, tol=v.tol, tol_mode=v.tol_mode, split_iterations=v.split_iterations,
                   prune=v.prune, min_split_count=v.min_split_count,
                   max_clusters=v.max_clusters, cell_size=v.cell_size,
                   refine_passes=v.refine_passes, init=None if previous is None or not
                   v.warm_start else previous.train_responsibilities, fit_rows=rows, **priors)


def summary(means: np.ndarray, covariances: np.ndarray, counts: np.ndarray,
            weights: np.ndarray) -> dict:
    """History entry of a cluster model (plain lists for JSON)."""
    return {"n_clusters": len(counts), "weights": np.asarray(weights).tolist(),
            "means": np.asarray(means).tolist(), "covariances": np.asarray(covariances).tolist(),
            "counts": np.asarray(counts).tolist()}


class BCE(RobustEstimator):
    """l2, then residual clustering -> cluster noise models -> re-solve (settings ``bce``)."""

    name = "bce"
    family = "paper"
    description = (
        "variational DP-GMM clustering of the residuals, each measurement re-weighted by its "
        "cluster")
    source = "Watson, Gross, Taylor, Leishman, ION GNSS+ 2019"

    def _next(self, problem: Problem, solution: Solution, iteration: int) -> Update | None:
        s = self.settings_.bce
        if iteration >= s.max_iterations:
            return None
        t0 = perf_counter()
        with stage("residuals"):
            data = self._residual_data(solution)
        times = {"residuals": perf_counter() - t0}
        labels, means, covs, info = self._partition(problem, solution, data, times)
        with stage("reweight"):
            sign = 1.0 if s.mean_sign == "authors" else -1.0
            if s.offsets == "none":
                # Zero-mean model: the second moment about 0 (the cluster's bias becomes
                # variance).
                covs, sign = covs + np.einsum("ki,kj->kij", means, means), 0.0
            noise = NoiseModel(covs[labels], sign * means[labels])
        return Update(noise, labels=labels, info=info, times=times)

    def _residual_data(self, solution: Solution) -> np.ndarray:
        """(N, d) residuals to cluster: raw ``h(x) - z``, or the shifted factors' (authors)."""
        if self.settings_.bce.mean_sign == "authors":
            return solution.r + solution.weighting.shift
        return solution.r

    def _partition(self, problem: Problem, solution: Solution, data: np.ndarray, times: dict
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict]:
        """Labels (N,), cluster means (K, d) and covariances (K, d, d) of the residuals."""
        t0 = perf_counter()
        s = self.settings_
        fit = self._cluster(data, s.bce.clustering, s.bce.vdp)
        times["clustering"] = perf_counter() - t0
        info = summary(fit.means, fit.covariances, fit.counts, fit.weights)
        info.update(free_energy=float(fit.free_energy), clustered_rows=self._clustered_rows)
        return fit.labels.astype(np.int64), fit.means, fit.covariances, info

    def fit(self, table):
        """As :meth:`RobustEstimator.fit`; the satellite of every row is kept (the strata of
        the clustering's subsample, bce-ad's control columns)."""
        self._satellites = table["sat"].to_numpy()
        return super().fit(table)

    def _cluster(self, data: np.ndarray, backend: str, v: VDPSettings):
        """:func:`cluster` with the estimator's seed, warm-started from the previous robust
        iteration's fit under ``v.warm_start`` (the first iteration of a fit starts cold)."""
        first = self.history_[-1]["iteration"] == 0
        strata = self._satellites[self.problem_.layout.rows]
        rows = fit_rows(len(data), backend, v, strata)
        self._clustered_rows = len(data) if rows is None else len(rows)
        fit = cluster(data, backend, v, self.settings_.seed,
                      None if first else getattr(self, "_previous_fit", None), rows)
        self._previous_fit = fit if v.warm_start else None
        return fit

    def _stopping(self) -> str:
        """The stopping rule in force (``bce.stopping``)."""
        return self.settings_.bce.stopping

    def _cost(self) -> str:
        """The cost the stopping rule compares (``bce.cost``)."""
        return self.settings_.bce.cost

    def _stop(self, history: list[dict]) -> bool:
        """gtsam checkConvergence against the previous cost (or the l2 cost: ``authors``); the
        'nll' cost uses an absolute tolerance per measurement (``bce.nll_tol``), the 'error'
        cost ``bce.absolute_tol`` / ``bce.relative_tol``."""
        s, rule, cost = self.settings_.bce, self._stopping(), self._cost()
        if rule == "never":
            return False
        key = "nll" if cost == "nll" else "cost"
        before = history[0][key] if rule == "authors" else history[-2][key]
        decrease = before - history[-1][key]
        if cost == "nll":
            return decrease <= s.nll_tol * self.problem_.layout.n_meas
        return decrease <= s.absolute_tol or decrease <= s.relative_tol * abs(before)
