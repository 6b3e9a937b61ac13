"""The one noise factory: a-priori covariances, per-measurement noise models and robust kernels.

Every measurement has a full ``d x d`` covariance (``d`` = 1 code only, 2 code and phase) and a
``shift`` added to its residual: the cost of a measurement is ``0.5 e' W e`` with
``e = h(x) - z + shift`` and ``W = cov^-1``. L2 uses the a-priori model; DCS and max-mixtures
rescale it at every linearisation; BCE/BCE-AD replace it by cluster covariances and means.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from bcead.core import compiled
from bcead.core.settings import NoiseSettings


@dataclass(frozen=True)
class NoiseModel:
    """Per-measurement Gaussian noise: ``cov`` (N, d, d) m^2 and residual ``shift`` (N, d) m."""

    cov: np.ndarray
    shift: np.ndarray

    @classmethod
    def diagonal(cls, variances: np.ndarray) -> NoiseModel:
        """Uncorrelated model from (N, d) variances (m^2)."""
        n, d = variances.shape
        cov = np.zeros((n, d, d))
        cov[:, np.arange(d), np.arange(d)] = variances
        return cls(cov, np.zeros((n, d)))

    @cached_property
    def info(self) -> np.ndarray:
        """(N, d, d) weight matrices ``cov^-1`` (computed once; read-only)."""
        info = inverse_spd(self.cov)
        info.flags.writeable = False
        return info

    def information(self) -> np.ndarray:
        """(N, d, d) weight matrices ``cov^-1``."""
        return self.info

    @cached_property
    def has_shift(self) -> bool:
        """Whether any residual shift is non-zero (else ``r + shift`` is ``r``)."""
        return bool(np.any(self.shift))

    def sigmas(self) -> np.ndarray:
        """(N, d) standard deviations of the observables, m."""
        return np.sqrt(np.einsum("nii->ni", self.cov))


def inverse_spd(cov: np.ndarray) -> np.ndarray:
    """Closed-form inverse of a stack of symmetric 1x1 or 2x2 matrices."""
    if cov.shape[-1] == 1:
        return 1.0 / cov
    a, b, c = cov[:, 0, 0], cov[:, 0, 1], cov[:, 1, 1]
    det = a * c - b * b
    out = np.empty_like(cov)
    out[:, 0, 0], out[:, 1, 1] = c / det, a / det
    out[:, 0, 1] = out[:, 1, 0] = -b / det
    return out


def logdet(cov: np.ndarray) -> np.ndarray:
    """(N,) log-determinant of a stack of 1x1 or 2x2 SPD matrices."""
    if cov.shape[-1] == 1:
        return np.log(cov[:, 0, 0])
    return np.log(cov[:, 0, 0] * cov[:, 1, 1] - cov[:, 0, 1] ** 2)


_LAST_TERMS: list = [None, ()]
"""The read-only weight stack :func:`info_terms` saw last, and its entries."""


def info_terms(info: np.ndarray) -> tuple[np.ndarray, ...]:
    """Contiguous entries ``(W00, W01, W10, W11)`` (d = 2) or ``(W00,)`` of the (N, d, d)
    stack ``info``. Those of the last READ-ONLY stack (:attr:`NoiseModel.info`, which cannot
    change) are kept, so the costs and the assemblies under one noise model read it once."""
    if _LAST_TERMS[0] is info:
        return _LAST_TERMS[1]
    index = [(0, 0)] if info.shape[1] == 1 else [(0, 0), (0, 1), (1, 0), (1, 1)]
    terms = tuple(np.ascontiguousarray(info[:, a, b]) for a, b in index)
    if not info.flags.writeable:
        _LAST_TERMS[:] = [info, terms]
    return terms


def mahalanobis2(e: np.ndarray, info: np.ndarray) -> np.ndarray:
    """(N,) squared whitened norm ``e' W e`` (closed form for d <= 2)."""
    out = np.empty(e.shape[0])
    compiled.mahalanobis(e, _NO_SHIFT, *_w_terms(info), out)
    return out


def _w_terms(info: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(W00, W01, W11)`` of :func:`info_terms` (``W00`` three times for code only)."""
    terms = info_terms(info)
    return (terms[0],) * 3 if len(terms) == 1 else (terms[0], terms[1], terms[3])


_NO_SHIFT = np.zeros((0, 1))


def weighted_residual(info: np.ndarray, e: np.ndarray) -> np.ndarray:
    """(N, d) ``W e`` (closed form for d <= 2)."""
    if e.shape[1] == 1:
        return info[:, 0, :] * e
    w00, w01, w10, w11 = info_terms(info)
    out = np.empty_like(e)
    out[:, 0] = w00 * e[:, 0] + w01 * e[:, 1]
    out[:, 1] = w10 * e[:, 0] + w11 * e[:, 1]
    return out


def elevation_factor(ns: NoiseSettings, sin_e: np.ndarray, snr: np.ndarray) -> np.ndarray:
    """Variance multiplier of the configured weighting ([BCE] examples/test_gnss_bce.cpp)."""
    s = np.maximum(sin_e, ns.min_sin_elevation)
    if ns.weighting in ("inverse_sin", "source"):
        return 1.0 / s
    if ns.weighting == "inverse_sin2":
        return 1.0 / s**2
    if ns.weighting == "cn0":
        cn0 = np.where(np.isfinite(snr), snr, ns.cn0_ref_dbhz)
        return 10.0 ** ((ns.cn0_ref_dbhz - cn0) / 10.0)
    return np.ones_like(s)


def base_variances(ns: NoiseSettings, noise_factors: tuple[float, float] = (1.0, 1.0)
                   ) -> tuple[float, float]:
    """Code and phase base variances, m^2, of the table's observables: the settings' (one
    frequency's) times the squared noise factors of a combination (the ionosphere-free one's
    2.978, table attributes ``code_noise_factor`` / ``phase_noise_factor``)."""
    code, phase = ns.code_var_m2, ns.phase_var_m2
    if noise_factors[0] != 1.0:
        code = code * noise_factors[0] ** 2
    if noise_factors[1] != 1.0:
        phase = phase * noise_factors[1] ** 2
    return code, phase


def apriori_noise(ns: NoiseSettings, dim: int, sin_e: np.ndarray, snr: np.ndarray,
                  pr_variance: np.ndarray, noise_factors: tuple[float, float] = (1.0, 1.0)
                  ) -> NoiseModel:
    """A-priori diagonal model: base variances times the weighting factor of each measurement."""
    factor = elevation_factor(ns, sin_e, snr)
    code_var, phase_var = base_variances(ns, noise_factors)
    code = code_var * factor
    if ns.weighting == "source":
        code = np.where(np.isfinite(pr_variance) & (pr_variance > 0), pr_variance, code)
    variances = code[:, None] if dim == 1 else np.stack([code, phase_var * factor], 1)
    return NoiseModel.diagonal(variances)


def unweighted_noise(ns: NoiseSettings, n: int, dim: int,
                     noise_factors: tuple[float, float] = (1.0, 1.0)) -> NoiseModel:
    """Base variances without any weighting (the authors' max-mixture inlier, 4.3)."""
    base = np.array(base_variances(ns, noise_factors))[:dim]
    return NoiseModel.diagonal(np.tile(base, (n, 1)))


def dcs_weight(chi2: np.ndarray, c: float) -> np.ndarray:
    """gtsam ``mEstimator.DCS(c).weight(e)`` from ``chi2 = e^2``: ``(2c / (c + e^2))^2``."""
    scale = np.where(chi2 > c, 2.0 * c / (c + chi2), 1.0)
    return scale * scale


def dcs_loss(chi2: np.ndarray, c: float) -> np.ndarray:
    """gtsam ``mEstimator.DCS(c).loss(e)``: ``e^2/2`` below c, ``c (3 e^2 - c) / (2 (c + e^2))``."""
    return np.where(chi2 > c, c * (3.0 * chi2 - c) / (2.0 * (c + chi2)), 0.5 * chi2)


@dataclass(frozen=True)
class Weighting:
    """What one linearisation uses: weights ``info`` (N, d, d), ``shift`` (N, d) and the
    measurement part of the cost, plus estimator-specific per-measurement ``extra`` arrays."""

    info: np.ndarray
    shift: np.ndarray
    cost: float
    extra: dict
    shifted: bool = True
    """False when ``shift`` is all zero: the effective residual is the raw one."""

    def effective(self, r: np.ndarray) -> np.ndarray:
        """The effective residual ``r + shift``."""
        return r + self.shift if self.shifted else r


def gaussian_weighting(noise: NoiseModel, r: np.ndarray) -> Weighting:
    """Plain Gaussian weighting: cost ``0.5 sum e' W e`` (gtsam's error, no log-det)."""
    info = noise.information()
    shifted = noise.has_shift
    cost = compiled.gaussian_cost(r, noise.shift if shifted else _NO_SHIFT, *_w_terms(info))
    return Weighting(info, noise.shift, cost, {}, shifted)
