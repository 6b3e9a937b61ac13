"""Gaussian mixtures with means fitted by expectation-maximisation (pure numpy, d <= 2 fast).

The self-tuning mixtures of :mod:`bcead.estimators.self_tuning` (Pfeifer and Protzel, ICRA 2019)
fit the residuals with :func:`fit_em` between solves; :func:`select_em` chooses the component
count by the Bayesian information criterion ``BIC = -2 log L + p log N`` with
``p = K (d + d (d + 1) / 2) + K - 1`` free parameters.

Start (deterministic, as libRSF's ``TuneErrorModel``): component ``k`` has mean 0, covariance
``(init_scale^k)^2 I`` and weight ``1 / K``, i.e. nested widths from the inlier scale up.

Examples
--------
>>> import numpy as np
>>> rng = np.random.default_rng(0)
>>> x = np.r_[rng.normal(0, 1, 900), rng.normal(20, 5, 100)][:, None]
>>> fit = select_em(x, max_components=3)
>>> fit.n_components, round(float(fit.weights[1]), 2)
(2, 0.1)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import logsumexp


@dataclass(frozen=True)
class EMFit:
    """A fitted mixture: ``weights`` (K,), ``means`` (K, d), ``covariances`` (K, d, d), the mean
    log-likelihood per sample, the EM iterations and the BIC."""

    weights: np.ndarray
    means: np.ndarray
    covariances: np.ndarray
    mean_log_likelihood: float
    n_iter: int
    bic: float

    @property
    def n_components(self) -> int:
        return len(self.weights)


def component_log_density(X: np.ndarray, means: np.ndarray, covariances: np.ndarray
                          ) -> np.ndarray:
    """(N, K) ``log N(x_n; mu_k, S_k)``."""
    d = X.shape[1]
    chol = np.linalg.cholesky(covariances)
    out = np.empty((len(X), len(means)))
    for k in range(len(means)):
        z = np.linalg.solve(chol[k], (X - means[k]).T)
        logdet = 2.0 * np.log(np.diag(chol[k])).sum()
        out[:, k] = -0.5 * (np.einsum("ij,ij->j", z, z) + logdet + d * np.log(2 * np.pi))
    return out


def _m_step(X: np.ndarray, resp: np.ndarray, min_variance: float
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    counts = resp.sum(axis=0) + 10 * np.finfo(float).eps
    means = resp.T @ X / counts[:, None]
    d = X.shape[1]
    covs = np.empty((len(counts), d, d))
    for k in range(len(counts)):
        diff = X - means[k]
        covs[k] = (resp[:, k, None] * diff).T @ diff / counts[k] + min_variance * np.eye(d)
    return counts / counts.sum(), means, covs


def fit_em(X: np.ndarray, weights: np.ndarray, means: np.ndarray, covariances: np.ndarray, *,
           tol: float = 1e-6, max_iter: int = 200, min_variance: float = 1e-6) -> EMFit:
    """EM from the given mixture until the mean log-likelihood rises by less than ``tol``."""
    X = np.asarray(X, float)
    previous = -np.inf
    n_iter = 0
    while n_iter < max_iter:
        n_iter += 1
        log_p = component_log_density(X, means, covariances) + np.log(weights)
        norm = logsumexp(log_p, axis=1)
        mean_ll = float(norm.mean())
        weights, means, covariances = _m_step(X, np.exp(log_p - norm[:, None]), min_variance)
        if mean_ll - previous < tol:
            break
        previous = mean_ll
    log_p = component_log_density(X, means, covariances) + np.log(weights)
    mean_ll = float(logsumexp(log_p, axis=1).mean())
    n, d = X.shape
    k = len(weights)
    params = k * (d + d * (d + 1) / 2) + k - 1
    return EMFit(weights, means, covariances, mean_ll, n_iter,
                 float(-2.0 * n * mean_ll + params * np.log(n)))


def nested_start(d: int, n_components: int, init_scale: float
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """libRSF's start: zero means, covariances ``(init_scale^k)^2 I``, equal weights."""
    scales = init_scale ** np.arange(n_components, dtype=float)
    covs = scales[:, None, None] ** 2 * np.eye(d)[None]
    return np.full(n_components, 1.0 / n_components), np.zeros((n_components, d)), covs


def select_em(X: np.ndarray, max_components: int = 4, *, init_scale: float = 10.0,
              tol: float = 1e-6, max_iter: int = 200, min_variance: float = 1e-6) -> EMFit:
    """The lowest-BIC EM fit over ``K = 1..max_components`` (ties: fewer components)."""
    X = np.asarray(X, float)
    best = None
    for k in range(1, max_components + 1):
        fit = fit_em(X, *nested_start(X.shape[1], k, init_scale), tol=tol, max_iter=max_iter,
                     min_variance=min_variance)
        if best is None or fit.bic < best.bic:
            best = fit
    return best
