"""The fitted-mixture result shared by both clustering backends, and the scikit-learn backend.

:class:`MixtureFit` is what :func:`bcead.learn.vdp.fit_vdp` and :func:`fit_sklearn` return: hard
labels plus each cluster's weight, mean, covariance and count, in libcluster's reporting
conventions (weights exp E[log pi], mean = posterior m, covariance = W^-1 / nu).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.linalg import solve_triangular
from scipy.special import digamma

from bcead.learn import _vb
from bcead.learn._checks import check_data, check_positive, make_prior, single_blas_thread
from bcead.learn.settings import VDPSettings

__all__ = ["MixtureFit", "fit_sklearn"]

_DEFAULTS = VDPSettings()
"""Prior defaults: those of :class:`bcead.learn.settings.VDPSettings`, their one home."""


@dataclass(frozen=True)
class MixtureFit:
    """A variational Gaussian mixture fitted to N samples of D features.

    Clusters are ordered by descending count (ties keep the fitting order).

    Attributes
    ----------
    labels : ndarray of int, shape (N,)
        Hard assignment: the cluster of largest responsibility of every sample.
    weights : ndarray, shape (K,)
        exp(E[log pi_k]) as libcluster reports them; they sum to slightly less than 1 (the rest
        is the DP tail, or mass lost to pruning). See :attr:`weights_normalized`.
    means : ndarray, shape (K, D)
        Posterior means m_k (data units; shrunk toward the prior mean by beta0 pseudo-counts).
    covariances : ndarray, shape (K, D, D)
        W_k^-1 / nu_k (data units squared), libcluster's and scikit-learn's convention; it
        includes the prior's inverse scale, about W0^-1 / N_k for small clusters.
    counts : ndarray, shape (K,)
        Expected number of samples per cluster, sum_n q_nk.
    free_energy : float
        Final variational free energy (negative ELBO, nats). For the scikit-learn backend it is
        minus ``lower_bound_``, which omits constant terms: do not compare across backends.
    n_iter : int
        VBEM passes over the full data (all restarts of the model search included; with
        ``fit_vdp(cell_size=...)`` the passes over the cells plus those over every sample).
    log_weights, dof, mean_precision : ndarray, shape (K,)
        E[log pi_k], nu_k and beta_k: with ``means`` and ``covariances`` the full posterior, used
        by :meth:`responsibilities`.
    converged : bool
        Whether the last VBEM run met its tolerance.
    backend : str
        ``"vdp"`` or ``"sklearn"``.
    train_responsibilities : ndarray, shape (K, N), optional
        q_nk of the training samples, clusters in the order above (``fit_vdp``; the start of a
        warm-started fit, ``fit_vdp(init=...)``).
    """

    labels: np.ndarray
    weights: np.ndarray
    means: np.ndarray
    covariances: np.ndarray
    counts: np.ndarray
    free_energy: float
    n_iter: int
    log_weights: np.ndarray
    dof: np.ndarray
    mean_precision: np.ndarray
    converged: bool = True
    backend: str = "vdp"
    train_responsibilities: np.ndarray | None = None

    @property
    def n_components(self) -> int:
        """Number of clusters K."""
        return len(self.weights)

    @property
    def weights_normalized(self) -> np.ndarray:
        """``weights`` rescaled to sum to 1."""
        return self.weights / self.weights.sum()

    def responsibilities(self, X: np.ndarray) -> np.ndarray:
        """Posterior cluster probabilities of new samples, shape (M, K).

        Uses the same variational E-step as the fit (expected log-likelihood under the posterior
        plus E[log pi]); for the training data it reproduces the fitted responsibilities.
        """
        x = check_data(X, name="X", min_samples=1)
        if x.shape[1] != self.means.shape[1]:
            raise ValueError(
                f"X has {x.shape[1]} features but the mixture was fitted on {self.means.shape[1]}"
            )
        logq = self._log_joint(x)
        logq -= logq.max(axis=1, keepdims=True)
        np.exp(logq, out=logq)
        logq /= logq.sum(axis=1, keepdims=True)
        return logq

    def predict(self, X: np.ndarray) -> np.ndarray:
        """Hard cluster labels of new samples, shape (M,)."""
        return np.argmax(self.responsibilities(X), axis=1)

    def _log_joint(self, x: np.ndarray) -> np.ndarray:
        d = x.shape[1]
        out = np.empty((len(x), self.n_components))
        scale_inv = self.covariances * self.dof[:, None, None]
        sum_psi = _vb._sum_digamma(self.dof, d)
        for k in range(self.n_components):  # a loop over clusters, vectorised over samples
            chol = np.linalg.cholesky(scale_inv[k])
            white = solve_triangular(chol, (x - self.means[k]).T, lower=True)
            logdet_w = -2.0 * np.log(np.diag(chol)).sum()
            const = 0.5 * (sum_psi[k] + logdet_w - d * (1.0 / self.mean_precision[k] + _vb.LOG_PI))
            out[:, k] = self.log_weights[k] + const - 0.5 * self.dof[k] * (white**2).sum(axis=0)
        return out

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready summary (lists of floats) for diagnostics; labels excluded."""
        return {
            "backend": self.backend,
            "n_components": self.n_components,
            "weights": self.weights.tolist(),
            "means": self.means.tolist(),
            "covariances": self.covariances.tolist(),
            "counts": self.counts.tolist(),
            "free_energy": float(self.free_energy),
            "n_iter": int(self.n_iter),
            "converged": bool(self.converged),
        }


def ordered_fit(
    q: np.ndarray,
    means: np.ndarray,
    covariances: np.ndarray,
    log_weights: np.ndarray,
    dof: np.ndarray,
    mean_precision: np.ndarray,
    *,
    free_energy: float,
    n_iter: int,
    converged: bool,
    backend: str,
    keep_responsibilities: bool = False,
) -> MixtureFit:
    """Build a :class:`MixtureFit` from responsibilities ``q`` (K, N), clusters by count
    (``keep_responsibilities``: ``q`` kept, in that order)."""
    counts = q.sum(axis=1)
    order = np.argsort(-counts, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    labels = rank[np.argmax(q, axis=0)] if q.shape[1] else np.zeros(0, dtype=int)
    return MixtureFit(
        labels=labels.astype(np.intp),
        weights=np.exp(log_weights[order]),
        means=means[order],
        covariances=covariances[order],
        counts=counts[order],
        free_energy=float(free_energy),
        n_iter=int(n_iter),
        log_weights=log_weights[order],
        dof=dof[order],
        mean_precision=mean_precision[order],
        converged=bool(converged),
        backend=backend,
        train_responsibilities=q[order] if keep_responsibilities else None,
    )


@single_blas_thread
def fit_sklearn(
    X: np.ndarray,
    *,
    n_components: int = _DEFAULTS.n_components,
    alpha: float = _DEFAULTS.alpha,
    beta0: float = _DEFAULTS.beta0,
    nu0: float | None = _DEFAULTS.nu0,
    w0_inv_scale: float = _DEFAULTS.w0_inv_scale,
    m0: float | np.ndarray = 0.0,
    tol: float = 1e-6,
    max_iter: int = 1000,
    n_init: int = 1,
    init_params: str = "kmeans",
    prune: float = _DEFAULTS.prune,
    random_state: int | None = 0,
) -> MixtureFit:
    """Truncated variational DP mixture with scikit-learn's ``BayesianGaussianMixture``.

    Priors default to those of :class:`bcead.learn.settings.VDPSettings`, the settings closest to
    libcluster (algorithms.md 1): concentration
    ``alpha``, ``mean_precision_prior=beta0``, ``mean_prior=m0``, ``degrees_of_freedom_prior=nu0``
    (= D) and ``covariance_prior = nu0 * w0_inv_scale * I``. Unlike libcluster, the truncation
    is fixed at ``n_components`` and fitting starts from k-means; components whose expected count
    is below ``prune`` are dropped from the result.

    Parameters
    ----------
    X : array_like, shape (N, D)
        Samples (data units, e.g. metres).
    n_components : int, default=20
        Truncation level (capped at N).
    alpha, beta0, nu0, w0_inv_scale, m0 : see :func:`bcead.learn.vdp.fit_vdp`.
    tol : float, default=1e-6
        Convergence threshold per sample: scikit-learn's ``tol`` applies to the change of its
        total lower bound, so ``tol * N`` is passed. Superfluous components die slowly in the
        truncated DP: at 1e-3 per sample, 20 components on three blobs stop at 8-10 clusters;
        1e-6 lets them die (a few hundred iterations).
    max_iter, n_init, init_params : passed to ``BayesianGaussianMixture``.
    prune : float, default=0.1
        Drop components with expected count below this (samples).
    random_state : int or None, default=0
        Seed of the k-means initialisation.

    Returns
    -------
    MixtureFit
        With ``backend="sklearn"``. ``reg_covar`` is 0: the Wishart prior keeps every covariance
        positive definite, so the posterior is the exact Gauss-Wishart one.
    """
    from sklearn.exceptions import ConvergenceWarning  # scikit-learn loads only here
    from sklearn.mixture import BayesianGaussianMixture

    x = check_data(X, name="X", min_samples=1)
    n, d = x.shape
    prior = make_prior(d, alpha=alpha, beta0=beta0, nu0=nu0, w0_inv_scale=w0_inv_scale, m0=m0)
    if n < 2:
        # scikit-learn needs two samples; the one-component posterior is exact here.
        return _single_component(x, prior)
    bgm = BayesianGaussianMixture(
        n_components=min(int(n_components), n),
        covariance_type="full",
        weight_concentration_prior_type="dirichlet_process",
        weight_concentration_prior=prior.alpha2,
        mean_precision_prior=prior.beta0,
        mean_prior=prior.m0,
        degrees_of_freedom_prior=prior.nu0,
        covariance_prior=prior.iw0,
        reg_covar=0.0,
        tol=check_positive("tol", tol) * n,
        max_iter=max_iter,
        n_init=n_init,
        init_params=init_params,
        random_state=random_state,
    )
    with warnings.catch_warnings():
        # k-means on data with fewer distinct points than components; harmless here
        warnings.filterwarnings(
            "ignore", message="Number of distinct clusters", category=ConvergenceWarning
        )
        bgm.fit(x)
    resp = bgm.predict_proba(x).T  # (K, N)
    keep = resp.sum(axis=1) >= prune
    a1, a2 = bgm.weight_concentration_
    psi_sum = digamma(a1 + a2)
    log_pi = digamma(a1) - psi_sum + np.concatenate(([0.0], np.cumsum(digamma(a2) - psi_sum)[:-1]))
    q = resp[keep]
    q = q / np.maximum(q.sum(axis=0), np.finfo(float).tiny)
    return ordered_fit(
        q,
        bgm.means_[keep],
        bgm.covariances_[keep],
        log_pi[keep],
        bgm.degrees_of_freedom_[keep],
        bgm.mean_precision_[keep],
        free_energy=-bgm.lower_bound_,
        n_iter=bgm.n_iter_,
        converged=bgm.converged_,
        backend="sklearn",
    )


def _single_component(x: np.ndarray, prior: _vb.Prior) -> MixtureFit:
    design = _vb.Design(x)
    res = _vb.vbem(
        design, np.ones((1, len(x))), prior.shifted(design.offset), tol=1e-5, max_iter=None
    )
    post = res.post
    return ordered_fit(
        res.q,
        post.means + design.offset,
        post.iw / post.nu[:, None, None],
        post.log_weights,
        post.nu,
        post.beta,
        free_energy=res.free_energy,
        n_iter=res.n_iter,
        converged=True,
        backend="sklearn",
    )
