"""Variational Bayes primitives of a Gaussian mixture with stick-breaking weights.

The model is libcluster's VDP (Steinberg's C++ library used by the BCE authors; Kurihara, Welling &
Vlassis 2006): a stick-breaking Dirichlet-process mixture of full-covariance Gaussians with one
Gauss-Wishart prior per cluster. Everything here is vectorised over samples and clusters; the data
live in a :class:`Design` (centred data plus their quadratic features) so that one matrix product
gives every cluster's sufficient statistics and another every sample's Mahalanobis distance.

Array layout: responsibilities and log-likelihoods are ``(K, N)`` (cluster-major), which makes the
reductions over clusters contiguous and fast.
"""

from __future__ import annotations

import functools
import logging
from dataclasses import dataclass

import numpy as np
from scipy.special import digamma

from bcead.learn import _vb_kernels

log = logging.getLogger(__name__)

LOG_PI = float(np.log(np.pi))
# libcluster starts every VBEM from F = DBL_MAX, so the first relative change is about 1.
_F_START = float(np.finfo(float).max)


def relative_change(f_old: float, f_new: float) -> float:
    """|f_old - f_new| / |f_old| as libcluster computes it (guarded against f_old = 0)."""
    return abs(f_old - f_new) / max(abs(f_old), np.finfo(float).tiny)


def change(f_old: float, f_new: float, per: float | None) -> float:
    """|f_old - f_new| relative to |f_old| (``per`` None, libcluster) or per ``per`` samples.

    The free energy's zero moves with the data units (N D log(scale) nats), so a relative
    test depends on the units and becomes arbitrarily strict where F is near 0; a change per
    sample does not.
    """
    return relative_change(f_old, f_new) if per is None else abs(f_old - f_new) / per


@dataclass(frozen=True)
class Prior:
    """Gauss-Wishart prior of every cluster and Beta prior of every stick (data units)."""

    m0: np.ndarray  # (D,) prior mean (data coordinates, or a Design's centred ones)
    beta0: float  # prior pseudo-count of the mean
    nu0: float  # Wishart degrees of freedom
    iw0: np.ndarray  # (D, D) inverse scale W0^-1
    alpha1: float  # stick prior Beta(alpha1, alpha2)
    alpha2: float

    def shifted(self, offset: np.ndarray) -> Prior:
        """The same prior in coordinates centred at ``offset`` (exact: only m0 moves)."""
        return Prior(self.m0 - offset, self.beta0, self.nu0, self.iw0, self.alpha1, self.alpha2)

    @functools.cached_property
    def logdet_w0(self) -> float:
        """log|W0| = -log|W0^-1|."""
        return -float(np.linalg.slogdet(self.iw0)[1])


class Design:
    """Data prepared for vectorised VBEM: centred samples and quadratic features.

    The features of a sample x (centred at the column means) are ``[1, x, vech(x x^T)]``, so that
    ``q @ features`` holds every cluster's count, first and second moments, and
    ``coef.T @ features.T`` every Mahalanobis distance. Centring keeps the cancellation in
    ``sum q x x^T - N xbar xbar^T`` small and is exact for the model (the prior mean moves with it).
    """

    def __init__(self, x: np.ndarray, offset: np.ndarray | None = None):
        x = np.asarray(x, dtype=float)
        self.offset = x.mean(axis=0) if offset is None else np.asarray(offset, dtype=float)
        self.x = x - self.offset
        self.n, self.d = self.x.shape
        self.iu = np.triu_indices(self.d)
        # (P, N) contiguous: rows are features
        self.features_t = _vb_kernels.quadratic_features(self.x, self.iu[0], self.iu[1])
        self.weights: np.ndarray | None = None  # samples per row (None: one each)
        self.total = float(self.n)  # samples in the design
        self.mean_features_t = self.features_t  # features per sample, for the E-step

    @classmethod
    def cells(cls, points: Design, cell: np.ndarray, n_cells: int) -> Design:
        """Rows = cells of samples that share their responsibilities (``cell`` per sample).

        A cell's features are the SUMS of its samples' features, so every M-step statistic is
        exact; its E-step uses their mean (the expected log-likelihood is linear in the
        features) and its log-normaliser counts ``weights`` times. The free energy of tied
        responsibilities bounds the samples' own from above (log-sum-exp is convex; Kurihara
        et al. 2006 with a kd-tree's leaves as cells).
        """
        counts = np.bincount(cell, minlength=n_cells).astype(float)
        if not (counts > 0).all():
            raise ValueError("every cell needs at least one sample")
        sums = np.stack([np.bincount(cell, row, n_cells) for row in points.features_t])
        out = cls.__new__(cls)
        out.offset, out.d, out.iu, out.n = points.offset, points.d, points.iu, n_cells
        out.features_t = np.ascontiguousarray(sums)
        out.weights = counts
        out.total = float(counts.sum())
        out.mean_features_t = np.ascontiguousarray(sums / counts)
        out.x = out.mean_features_t[1 : points.d + 1].T.copy()
        return out

    def subset(self, index: np.ndarray) -> Design:
        """The same design restricted to some rows (same centring)."""
        sub = Design.__new__(Design)
        sub.offset, sub.x = self.offset, self.x[index]
        sub.n, sub.d, sub.iu = len(index), self.d, self.iu
        sub.features_t = np.ascontiguousarray(self.features_t[:, index])
        if self.weights is None:
            sub.weights, sub.mean_features_t, sub.total = None, sub.features_t, float(sub.n)
        else:
            sub.weights = self.weights[index]
            sub.total = float(sub.weights.sum())
            sub.mean_features_t = np.ascontiguousarray(self.mean_features_t[:, index])
        return sub


@dataclass(frozen=True)
class Posterior:
    """Variational posterior of K clusters and their sticks (centred coordinates)."""

    counts: np.ndarray  # (K,) N_k = sum of q, from the M-step
    nu: np.ndarray  # (K,)
    beta: np.ndarray  # (K,)
    means: np.ndarray  # (K, D) posterior m
    iw: np.ndarray  # (K, D, D) posterior inverse scale W^-1
    logdet_w: np.ndarray  # (K,) log|W|
    kl_clusters: np.ndarray  # (K,) KL[q(mu, Lambda) || p(mu, Lambda)] per cluster
    log_weights: np.ndarray  # (K,) E[log pi_k]
    kl_sticks: float  # KL of the K stick posteriors
    coef: np.ndarray  # (K, P) E-step coefficients: coef_k . features(x) = E_q log N(x | k)

    @property
    def kl(self) -> float:
        """Total KL of the parameters: the model part of the free energy."""
        return float(self.kl_clusters.sum() + self.kl_sticks)

    def take(self, keep: np.ndarray) -> Posterior:
        """Cluster subset (weights untouched; see :func:`sticks` to recompute them)."""
        return Posterior(
            self.counts[keep],
            self.nu[keep],
            self.beta[keep],
            self.means[keep],
            self.iw[keep],
            self.logdet_w[keep],
            self.kl_clusters[keep],
            self.log_weights[keep],
            self.kl_sticks,
            self.coef[keep],
        )


def sticks(counts: np.ndarray, prior: Prior) -> tuple[np.ndarray, float]:
    """Stick-breaking posterior: E[log pi_k] and the KL of the K sticks.

    As in libcluster, the sticks are ordered by descending expected count before the tail sums of
    the second Beta parameter are taken (stable sort: ties keep the column order). The K clusters
    are the only ones with data, so the DP tail beyond them stays at the prior (zero KL).
    """
    log_pi, kl = _vb_kernels.sticks(np.asarray(counts, dtype=float), prior.alpha1, prior.alpha2)
    return log_pi, float(kl)


def _sum_digamma(nu: np.ndarray, d: int) -> np.ndarray:
    """sum_{l=1..D} psi((nu + 1 - l) / 2) for every cluster."""
    ell = np.arange(1, d + 1)
    return digamma((nu[:, None] + 1.0 - ell) / 2.0).sum(axis=1)


def m_step(design: Design, q: np.ndarray, prior: Prior) -> Posterior:
    """Posterior of every cluster and stick given responsibilities ``q`` (K, N)."""
    stats = (design.features_t @ q.T).T  # (K, P); this orientation is the faster GEMM
    out = _vb_kernels.posterior(
        np.ascontiguousarray(stats), design.d, design.iu[0], design.iu[1], prior.m0,
        prior.beta0, prior.nu0, prior.iw0, prior.logdet_w0, prior.alpha1, prior.alpha2)
    counts, nu, beta, means, iw, logdet_w, kl_clusters, log_weights, kl_sticks, coef = out
    return Posterior(counts, nu, beta, means, iw, logdet_w, kl_clusters, log_weights,
                     float(kl_sticks), coef)


def expected_loglike(design: Design, post: Posterior) -> np.ndarray:
    """E_q[log N(x_n | mu_k, Lambda_k)] for every cluster and sample, (K, N)."""
    return post.coef @ design.features_t


def e_step(design: Design, post: Posterior, out: np.ndarray | None = None
           ) -> tuple[np.ndarray, float]:
    """Responsibilities (K, N) and -sum_n log sum_k exp(E log pi_k + E log N_nk).

    ``out``: a C-contiguous (K, N) float array the responsibilities are written into (its
    values are not read) instead of a new one.
    """
    coef = post.coef.copy()
    coef[:, 0] += post.log_weights  # the constant feature carries E[log pi_k] too
    logq = np.matmul(coef, design.mean_features_t, out=out)
    top, norm = _vb_kernels.normalise_columns(logq)
    if design.weights is None:
        return logq, -float(np.log(norm).sum() + top.sum())
    return logq, -float((np.log(norm) + top) @ design.weights)


@dataclass(frozen=True)
class VbemResult:
    """State after a VBEM run: the last M-step posterior and the E-step that followed it."""

    post: Posterior
    q: np.ndarray  # (K, N)
    free_energy: float
    n_iter: int
    converged: bool
    trace: tuple[float, ...]


def vbem(
    design: Design, q: np.ndarray, prior: Prior, *, tol: float, max_iter: int | None,
    per_sample: bool = False,
) -> VbemResult:
    """VBEM from responsibilities ``q`` until |dF/F| <= tol (libcluster's vbem).

    ``per_sample``: until |dF| <= tol * N instead (N the design's samples).

    ``max_iter`` follows libcluster's ``maxit``: the do-while loop runs at most ``max_iter + 1``
    passes (None = no limit). The free energy is F = KL(params) - sum_n log sum_k exp(...), the
    exact negative evidence lower bound of the (M-step, E-step) pair, so it never increases.
    """
    per = design.total if per_sample else None
    f = _F_START
    trace: list[float] = []
    i = 0
    given, spare = q, None
    while True:
        f_old = f
        post = m_step(design, q, prior)
        # The responsibilities the M-step read are not needed again, so the next E-step
        # writes into them (never into the caller's ``q``): a run allocates two (K, N)
        # arrays, not one per pass (fresh pages cost as much as the product on large N).
        read = q
        q, f_data = e_step(design, post, out=spare)
        spare = None if read is given else read
        f = f_data + post.kl
        trace.append(f)
        if f > f_old and change(f_old, f, per) > tol / 10.0:
            # libcluster throws "Free energy increase!" here; we report and carry on.
            log.warning("VBEM free energy increased from %.12g to %.12g", f_old, f)
        converged = not change(f_old, f, per) > tol
        if converged:
            break
        if max_iter is not None and not i < max_iter:
            break
        i += 1
    return VbemResult(post, q, f, len(trace), converged, tuple(trace))
