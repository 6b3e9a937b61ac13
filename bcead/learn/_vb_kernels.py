"""Compiled (numba) parameter step of the variational mixture: posterior, KL and E-step
coefficients of every cluster from its sufficient statistics.

The step is O(K D^3) per VBEM pass, against O(K N D^2) for the two products over the samples
(left to BLAS in :mod:`bcead.learn._vb`), but in numpy it is some 60 calls on arrays of a few
elements (batched Cholesky factors, inverses, digamma): about 0.5 ms per pass, which dominated
the split search on small designs (a cluster's samples, the kd-tree cells of 1e4 measurements).
Compiled it costs a few microseconds. The arithmetic is that of the numpy step up to rounding:
the Cholesky factor and its inverse are computed here, digamma by its recurrence and asymptotic
series (Abramowitz & Stegun 6.3.5, 6.3.18; error below 1e-16 for x >= 10), log Gamma by the C
library's ``lgamma``.
"""

from __future__ import annotations

import math

import numpy as np

from bcead.jit import kernel

LOG_PI = math.log(math.pi)


@kernel
def digamma(x: float) -> float:
    """psi(x) for x > 0."""
    shift = 0.0
    while x < 10.0:
        shift -= 1.0 / x
        x += 1.0
    f = 1.0 / (x * x)
    series = f * (-1.0 / 12 + f * (1.0 / 120 + f * (-1.0 / 252 + f * (
        1.0 / 240 + f * (-1.0 / 132 + f * (691.0 / 32760 + f * (-1.0 / 12)))))))
    return shift + math.log(x) - 0.5 / x + series


@kernel
def _sum_digamma(nu: float, d: int) -> float:
    total = 0.0
    for ell in range(1, d + 1):
        total += digamma((nu + 1.0 - ell) / 2.0)
    return total


@kernel
def _sum_gammaln(nu: float, d: int) -> float:
    total = 0.0
    for ell in range(1, d + 1):
        total += math.lgamma((nu + 1.0 - ell) / 2.0)
    return total


@kernel
def sticks(counts: np.ndarray, alpha1: float, alpha2: float):
    """E[log pi_k] (K,) and the KL of the K stick posteriors; sticks ordered by descending
    count (stable) before the tail sums, as libcluster does."""
    k = counts.size
    order = np.argsort(-counts, kind="mergesort")
    log_pi = np.empty(k)
    total = counts.sum()
    log_beta_prior = math.lgamma(alpha1) + math.lgamma(alpha2) - math.lgamma(alpha1 + alpha2)
    tail, prefix, kl = 0.0, 0.0, 0.0
    for r in range(k):
        n = counts[order[r]]
        tail += n
        a1 = alpha1 + n
        a2 = alpha2 + (total - tail)
        psi_sum = digamma(a1 + a2)
        e_log_v = digamma(a1) - psi_sum
        e_log_1mv = digamma(a2) - psi_sum
        log_pi[order[r]] = e_log_v + prefix
        prefix += e_log_1mv
        kl += (log_beta_prior + math.lgamma(a1 + a2) - math.lgamma(a1) - math.lgamma(a2)
               + (a1 - alpha1) * e_log_v + (a2 - alpha2) * e_log_1mv)
    return log_pi, kl


@kernel
def _cholesky_inverse(a: np.ndarray, prec: np.ndarray) -> float:
    """Write a^-1 (symmetric positive definite ``a``) into ``prec``; return log|a|."""
    d = a.shape[0]
    low = np.zeros((d, d))
    logdet = 0.0
    for j in range(d):
        s = a[j, j]
        for m in range(j):
            s -= low[j, m] * low[j, m]
        if not s > 0.0:
            raise np.linalg.LinAlgError("Matrix is not positive definite")
        low[j, j] = math.sqrt(s)
        logdet += 2.0 * math.log(low[j, j])
        for i in range(j + 1, d):
            s = a[i, j]
            for m in range(j):
                s -= low[i, m] * low[j, m]
            low[i, j] = s / low[j, j]
    inv_low = np.zeros((d, d))  # L^-1, lower triangular
    for j in range(d):
        inv_low[j, j] = 1.0 / low[j, j]
        for i in range(j + 1, d):
            s = 0.0
            for m in range(j, i):
                s -= low[i, m] * inv_low[m, j]
            inv_low[i, j] = s / low[i, i]
    for i in range(d):  # a^-1 = L^-T L^-1
        for j in range(i + 1):
            s = 0.0
            for m in range(i, d):
                s += inv_low[m, i] * inv_low[m, j]
            prec[i, j] = s
            prec[j, i] = s
    return logdet


@kernel
def _coefficients(coef, k, prec, means, nu, beta, logdet_w, sum_psi, iu0, iu1) -> None:
    """Row k of the E-step coefficients from W_k = ``prec``: E log N = 0.5 [sum_d psi((nu + 1 -
    d) / 2) + log|W| - D (1/beta + log pi)] - 0.5 nu (x - m)' W (x - m), expanded over the
    features [1, x, vech(x x')]."""
    d = means.shape[1]
    scale = -0.5 * nu
    quad = 0.0
    for i in range(d):
        s = 0.0
        for j in range(d):
            s += prec[i, j] * means[k, j]
        quad += means[k, i] * s
        coef[k, 1 + i] = scale * (-2.0 * s)
    coef[k, 0] = scale * quad + 0.5 * (sum_psi + logdet_w - d * (1.0 / beta + LOG_PI))
    for t in range(iu0.size):
        factor = 1.0 if iu0[t] == iu1[t] else 2.0
        coef[k, d + 1 + t] = scale * (prec[iu0[t], iu1[t]] * factor)


@kernel
def coefficients(nu, beta, means, iw, iu0, iu1) -> np.ndarray:
    """(K, P) E-step coefficients of clusters given by their posterior parameters."""
    k_all, d = means.shape
    coef = np.empty((k_all, 1 + d + iu0.size))
    prec = np.empty((d, d))
    for k in range(k_all):
        logdet_w = -_cholesky_inverse(iw[k], prec)
        _coefficients(coef, k, prec, means, nu[k], beta[k], logdet_w, _sum_digamma(nu[k], d),
                      iu0, iu1)
    return coef


@kernel
def posterior(stats, d, iu0, iu1, m0, beta0, nu0, iw0, logdet_w0, alpha1, alpha2):
    """Every cluster's Gauss-Wishart posterior from its statistics ``stats`` (K, P) =
    [count, sum x, sum vech(x x')] (centred coordinates).

    Returns counts, nu, beta, means (K, D), iw (K, D, D), logdet_w = log|W|, the KL of every
    cluster (libcluster's GaussWish::fenergy), E[log pi] and the sticks' KL, and the E-step
    coefficients (K, P): c_k . [1, x, vech(x x')] = E_q[log N(x | mu_k, Lambda_k)].
    """
    k_all, p = stats.shape
    counts = stats[:, 0].copy()
    nu = nu0 + counts
    beta = beta0 + counts
    means = np.empty((k_all, d))
    iw = np.empty((k_all, d, d))
    logdet_w = np.empty(k_all)
    kl = np.empty(k_all)
    coef = np.empty((k_all, p))
    prec = np.empty((d, d))
    const_prior = _sum_gammaln(nu0, d)
    xbar = np.empty(d)
    dev = np.empty(d)
    dm = np.empty(d)
    for k in range(k_all):
        n = counts[k]
        s2 = np.empty((d, d))
        for t in range(iu0.size):
            s2[iu0[t], iu1[t]] = stats[k, d + 1 + t]
            s2[iu1[t], iu0[t]] = stats[k, d + 1 + t]
        for i in range(d):
            xbar[i] = stats[k, 1 + i] / n if n > 0 else 0.0
            means[k, i] = (beta0 * m0[i] + stats[k, 1 + i]) / beta[k]
            dev[i] = xbar[i] - m0[i]
        shrink = beta0 * n / beta[k]
        for i in range(d):
            for j in range(d):
                iw[k, i, j] = (iw0[i, j] + (s2[i, j] - xbar[i] * stats[k, 1 + j])
                               + shrink * (dev[i] * dev[j]))
        for i in range(d):
            for j in range(i):
                sym = 0.5 * (iw[k, i, j] + iw[k, j, i])
                iw[k, i, j] = sym
                iw[k, j, i] = sym
        logdet_w[k] = -_cholesky_inverse(iw[k], prec)
        trace, maha = 0.0, 0.0
        for i in range(d):
            dm[i] = means[k, i] - m0[i]
        for i in range(d):
            s = 0.0
            for j in range(d):
                trace += prec[i, j] * iw0[j, i]
                s += prec[i, j] * dm[j]
            maha += dm[i] * s
        ratio = beta0 / beta[k]
        sum_psi = _sum_digamma(nu[k], d)
        kl[k] = (const_prior - _sum_gammaln(nu[k], d)
                 + 0.5 * (d * (ratio - 1.0 - nu[k] - math.log(ratio))
                          + nu[k] * (trace + beta0 * maha)
                          + nu0 * (logdet_w0 - logdet_w[k])
                          + n * sum_psi))
        _coefficients(coef, k, prec, means, nu[k], beta[k], logdet_w[k], sum_psi, iu0, iu1)
    log_weights, kl_sticks = sticks(counts, alpha1, alpha2)
    return counts, nu, beta, means, iw, logdet_w, kl, log_weights, kl_sticks, coef


_EXP_ZERO = -745.2
"""Below this exp underflows to exactly 0.0 in float64 (the smallest subnormal is exp(-744.44));
the C library takes its slow underflow path there, so the kernel writes the 0 itself."""
_BLOCK = 512
"""Samples per block of :func:`normalise_columns`: the block's K rows stay in the L1/L2 cache."""


@kernel
def normalise_columns(logq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Softmax over the clusters of every sample, in place: ``logq`` (K, N) log-joints become
    responsibilities. Returns each sample's largest log-joint ``top`` (N,) and
    ``norm`` = sum_k exp(logq_kn - top_n) (N,).

    The arithmetic of numpy's ``top = logq.max(0); logq -= top; exp; norm = logq.sum(0);
    logq /= norm`` (the sum over the clusters in their order), in one sweep per block of
    samples instead of five over the whole (K, N) array.
    """
    k_all, n = logq.shape
    top = np.empty(n)
    norm = np.empty(n)
    for start in range(0, n, _BLOCK):
        stop = min(start + _BLOCK, n)
        for j in range(start, stop):
            top[j] = logq[0, j]
            norm[j] = 0.0
        for k in range(1, k_all):
            for j in range(start, stop):
                top[j] = max(top[j], logq[k, j])
        for k in range(k_all):
            for j in range(start, stop):
                v = logq[k, j] - top[j]
                e = 0.0 if v < _EXP_ZERO else math.exp(v)
                logq[k, j] = e
                norm[j] += e
        for k in range(k_all):
            for j in range(start, stop):
                logq[k, j] /= norm[j]
    return top, norm


@kernel
def quadratic_features(x: np.ndarray, iu0: np.ndarray, iu1: np.ndarray) -> np.ndarray:
    """(1 + D + T, N) rows ``[1, x, x_i x_j for (i, j) in zip(iu0, iu1)]`` of the samples
    ``x`` (N, D), written once into one C-contiguous array."""
    n, d = x.shape
    out = np.empty((1 + d + iu0.size, n))
    for j in range(n):
        out[0, j] = 1.0
    for i in range(d):
        for j in range(n):
            out[1 + i, j] = x[j, i]
    for t in range(iu0.size):
        a, b = iu0[t], iu1[t]
        for j in range(n):
            out[1 + d + t, j] = x[j, a] * x[j, b]
    return out
