"""BCE-AD: BCE over the augmented data space (Watson et al., the paper this project reproduces).

Every robust iteration: augment the residuals with metadata ``[rho, Phi, elevation, azimuth,
signal strength]`` (absent features skipped: no Phi without phase, no SS without C/N0),
standardise, select features anew with MCFS (:func:`bcead.learn.mcfs`), cluster the selected
features with the DP-GMM, then compute each cluster's mean and covariance in the RESIDUAL domain
from the measurements assigned to it, and use those as the new noise model (paper.md loop e-f).

Tiny clusters: the residual statistics are the Gauss-Wishart posterior with the members' mean
a-priori covariance as prior guess worth ``bce_ad.prior_count`` (nu0) measurements and a mean
shrunk toward 0 by ``bce_ad.mean_count`` (beta0) pseudo-counts,
``mu = N xbar / (beta0 + N)``, ``S = (nu0 S0 + scatter + beta0 N / (beta0 + N) xbar xbar') /
(nu0 + N)``: a one-member cluster gets about the a-priori model, a large one its sample moments
(libcluster's reporting convention with a physically scaled prior instead of ``D I``).

Clustering: ``bce_ad.vdp`` (the paper's truncation level M* and the kd-tree acceleration of the
VDP it cites), the backend of ``bce.clustering``; iterations: ``bce.max_iterations`` and
``bce_ad.stopping`` (else ``bce.stopping``).
"""

from __future__ import annotations

from time import perf_counter

import numpy as np

from bcead.core.problem import Problem
from bcead.core.solve import Solution
from bcead.estimators.bce import BCE, cluster, summary
from bcead.settings import BCEADSettings


def augmented_features(problem: Problem, residuals: np.ndarray, wanted: tuple[str, ...]
                       ) -> tuple[np.ndarray, list[str]]:
    """(N, F) feature matrix and names; metadata NaNs are filled with the feature's median."""
    model = problem.model
    columns = {"rho": residuals[:, 0],
               "phi": residuals[:, 1] if residuals.shape[1] > 1 else None,
               "elevation": model.elevation, "azimuth": model.azimuth, "snr": model.snr}
    names, data = [], []
    for name in wanted:
        col = columns.get(name)
        if col is None or not np.isfinite(col).any():
            continue
        col = np.where(np.isfinite(col), col, np.nanmedian(col))
        names.append(name)
        data.append(col)
    return np.stack(data, axis=1), names


def standardize(X: np.ndarray, how: str) -> np.ndarray:
    """Per-column ``zscore`` / ``robust`` (median, 1.4826 MAD) scaling, or ``none``."""
    if how == "none":
        return X
    if how == "robust":
        centre = np.median(X, axis=0)
        scale = 1.4826 * np.median(np.abs(X - centre), axis=0)
        scale = np.where(scale > 0, scale, X.std(axis=0))
    else:
        centre, scale = X.mean(axis=0), X.std(axis=0)
    return (X - centre) / np.where(scale > 0, scale, 1.0)


def residual_statistics(residuals: np.ndarray, labels: np.ndarray, n_clusters: int,
                        prior_cov: np.ndarray, settings: BCEADSettings
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-cluster mean (K, d), covariance (K, d, d) and member count (K,) in residual units."""
    d = residuals.shape[1]
    counts = np.bincount(labels, minlength=n_clusters).astype(float)
    safe = np.maximum(counts, 1.0)
    sums = np.stack([np.bincount(labels, residuals[:, i], n_clusters) for i in range(d)], 1)
    xbar = sums / safe[:, None]
    outer = np.einsum("ni,nj->nij", residuals, residuals).reshape(len(labels), d * d)
    second = np.stack([np.bincount(labels, outer[:, k], n_clusters) for k in range(d * d)], 1)
    scatter = second.reshape(n_clusters, d, d) - counts[:, None, None] * np.einsum(
        "ki,kj->kij", xbar, xbar)
    s0 = np.stack([np.bincount(labels, prior_cov.reshape(len(labels), d * d)[:, k], n_clusters)
                   for k in range(d * d)], 1).reshape(n_clusters, d, d) / safe[:, None, None]
    nu0, beta0 = settings.prior_count, settings.mean_count
    shrink = (beta0 * counts / (beta0 + counts))[:, None, None]
    cov = (nu0 * s0 + scatter + shrink * np.einsum("ki,kj->kij", xbar, xbar)) / \
        (nu0 + counts)[:, None, None]
    means = counts[:, None] * xbar / (beta0 + counts)[:, None]
    return means, cov, counts


class BCEAD(BCE):
    """BCE whose partition comes from MCFS-selected augmented features (settings ``bce_ad``)."""

    name = "bce-ad"
    family = "paper"
    description = (
        "BCE over residuals augmented with elevation, azimuth and C/N0, features chosen anew each"
        " iteration by MCFS")
    source = "Watson, Gross, Taylor, Leishman, BCE-AD (paper-bce-ad.tex)"

    def _stopping(self) -> str:
        """``bce_ad.stopping``, else ``bce.stopping``."""
        return self.settings_.bce_ad.stopping or self.settings_.bce.stopping

    def _partition(self, problem: Problem, solution: Solution, data: np.ndarray, times: dict
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict]:
        from bcead.learn import mcfs

        s, seed = self.settings_.bce_ad, self.settings_.seed
        t0 = perf_counter()
        features, names = augmented_features(problem, data, s.features)
        z = standardize(features, s.standardize)
        m = s.mcfs
        sel = mcfs(z, n_clusters=m.n_clusters, n_features=m.n_features,
                   n_neighbors=m.n_neighbors, kernel=m.kernel, bandwidth=m.bandwidth,
                   max_samples=m.max_samples, selection=m.selection, threshold=m.threshold,
                   random_state=seed)
        chosen = sel.selected if len(sel.selected) else np.array([int(np.argmax(sel.scores))])
        if s.keep_residuals:
            residual_cols = [j for j, name in enumerate(names) if name in ("rho", "phi")]
            chosen = np.union1d(chosen, residual_cols).astype(np.int64)
        times["features"] = perf_counter() - t0
        t1 = perf_counter()
        fit = cluster(z[:, chosen], self.settings_.bce.clustering, s.vdp, seed)
        labels = fit.labels.astype(np.int64)
        times["clustering"] = perf_counter() - t1
        means, covs, counts = residual_statistics(data, labels, fit.n_components,
                                                  problem.apriori.cov, s)
        info = summary(means, covs, counts, fit.weights)
        info.update(selected=[names[j] for j in chosen], features=names,
                    scores=sel.scores.tolist(), free_energy=float(fit.free_energy))
        return labels, means, covs, info
