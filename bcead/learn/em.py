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


def _log_density_rows(columns: list[np.ndarray], means: np.ndarray, covariances: np.ndarray
                      ) -> np.ndarray:
    """(K, N) ``log N(x_n; mu_k, S_k)`` of the data given as ``d`` contiguous columns (rows of
    length N keep every reduction element-wise: fast for the small K and d used here)."""
    d = len(columns)
    info = np.linalg.inv(covariances)
    logdet = np.linalg.slogdet(covariances)[1]
    out = np.empty((len(means), len(columns[0])))
    for k in range(len(means)):
        diff = [c - means[k, i] for i, c in enumerate(columns)]
        m2 = sum(info[k, i, j] * diff[i] * diff[j] for i in range(d) for j in range(d))
        out[k] = -0.5 * (m2 + logdet[k] + d * np.log(2 * np.pi))
    return out


def _columns(X: np.ndarray) -> list[np.ndarray]:
    return [np.ascontiguousarray(X[:, i], dtype=float) for i in range(X.shape[1])]


def component_log_density(X: np.ndarray, means: np.ndarray, covariances: np.ndarray
                          ) -> np.ndarray:
    """(N, K) ``log N(x_n; mu_k, S_k)``."""
    return _log_density_rows(_columns(X), means, covariances).T


def log_normaliser(log_p: np.ndarray) -> np.ndarray:
    """(N,) ``log sum_k exp(log_p[:, k])``, stable."""
    return _row_normaliser(np.ascontiguousarray(log_p.T))


def _row_normaliser(rows: np.ndarray) -> np.ndarray:
    top = rows.max(axis=0)
    return top + np.log(np.exp(rows - top).sum(axis=0))


def _m_step(columns: list[np.ndarray], resp: np.ndarray, min_variance: float
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Weights, means and covariances from the (K, N) responsibilities (element-wise sums,
    not BLAS dot products: those are slow on the OpenBLAS core types of some machines)."""
    d, k_n = len(columns), len(resp)
    counts = resp.sum(axis=1) + 10 * np.finfo(float).eps
    means = np.array([[(resp[k] * c).sum() for c in columns] for k in range(k_n)])
    means /= counts[:, None]
    covs = np.empty((k_n, d, d))
    for k in range(k_n):
        diff = [c - means[k, i] for i, c in enumerate(columns)]
        for i in range(d):
            weighted = resp[k] * diff[i]
            for j in range(i, d):
                covs[k, i, j] = covs[k, j, i] = (weighted * diff[j]).sum() / counts[k]
        covs[k] += min_variance * np.eye(d)
    return counts / counts.sum(), means, covs


def fit_em(X: np.ndarray, weights: np.ndarray, means: np.ndarray, covariances: np.ndarray, *,
           tol: float = 1e-6, max_iter: int = 200, min_variance: float = 1e-6) -> EMFit:
    """EM from the given mixture until the mean log-likelihood rises by less than ``tol``."""
    columns = _columns(np.asarray(X, float))
    previous = -np.inf
    n_iter = 0
    while n_iter < max_iter:
        n_iter += 1
        log_p = _log_density_rows(columns, means, covariances) + np.log(weights)[:, None]
        norm = _row_normaliser(log_p)
        mean_ll = float(norm.mean())
        weights, means, covariances = _m_step(columns, np.exp(log_p - norm), min_variance)
        if mean_ll - previous < tol:
            break
        previous = mean_ll
    log_p = _log_density_rows(columns, means, covariances) + np.log(weights)[:, None]
    mean_ll = float(_row_normaliser(log_p).mean())
    n, d = len(columns[0]), len(columns)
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
