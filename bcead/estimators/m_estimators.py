"""M-estimators (Huber, Cauchy, Geman-McClure, Tukey, Welsch) as gtsam's ``mEstimator`` kernels.

After the l2 solve, one robust solve from the start (``start``: the l2 solution, or the
per-epoch single point positions), converged in position (:mod:`bcead.core.solve`): at EVERY
linearisation each measurement's weight is recomputed from its whitened error norm
``x = sqrt(e' W e)`` under the a-priori model (``block: true``, gtsam's ``Robust`` noise on the
[code, phase] factor with the ``Block`` reweight scheme) or per observable (``block: false``),
and the step minimises ``sum rho(x)`` as gtsam's LM with a robust noise model does (IRLS).
Weight and loss functions are gtsam 4.3's (``gtsam/linear/LossFunctions.h``), tested
numerically against its ``weight()`` / ``loss()``, and so are the default constants except
Cauchy's (``cauchy.c``: 2.3849, the 95 %-efficiency constant, instead of gtsam's 0.1, under which
the trajectory breaks down):

=============  ================================  ============================================
kernel         weight ``w(x)``                    loss ``rho(x)``
=============  ================================  ============================================
Huber (k)      1 if x <= k, else k / x           x^2 / 2 if x <= k, else k x - k^2 / 2
Cauchy (k)     k^2 / (k^2 + x^2)                 k^2 / 2 log(1 + x^2 / k^2)
Geman-McClure  c^4 / (c^2 + x^2)^2               c^2 x^2 / (2 (c^2 + x^2))
Tukey (c)      (1 - x^2/c^2)^2 if x <= c, else 0 c^2/6 (1 - (1 - x^2/c^2)^3), c^2/6 beyond
Welsch (c)     exp(-x^2 / c^2)                   c^2 / 2 (1 - exp(-x^2 / c^2))
=============  ================================  ============================================

A weight is floored at :data:`MIN_WEIGHT` (Tukey's is 0 beyond c) so that every measurement keeps
a finite effective sigma in the diagnostics; at 1e-12 it adds nothing to the solution.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from bcead.core.base import RobustEstimator, Update
from bcead.core.noise import NoiseModel, Weighting, mahalanobis2
from bcead.core.problem import Problem
from bcead.core.solve import Reweight, Solution

MIN_WEIGHT = 1e-12
"""Floor of every robust weight (a zero weight would make the effective variance infinite)."""

Kernel = Callable[[np.ndarray, float], tuple[np.ndarray, np.ndarray]]
"""``kernel(x, c) -> (weight, loss)`` of whitened error norms ``x >= 0``."""


def huber(x: np.ndarray, k: float) -> tuple[np.ndarray, np.ndarray]:
    """gtsam ``Huber(k)``: weight and loss of the whitened error norm ``x``."""
    inside = x <= k
    w = np.where(inside, 1.0, k / np.where(inside, 1.0, x))
    return w, np.where(inside, 0.5 * x * x, k * x - 0.5 * k * k)


def cauchy(x: np.ndarray, k: float) -> tuple[np.ndarray, np.ndarray]:
    """gtsam ``Cauchy(k)``."""
    k2 = k * k
    return k2 / (k2 + x * x), 0.5 * k2 * np.log1p(x * x / k2)


def geman_mcclure(x: np.ndarray, c: float) -> tuple[np.ndarray, np.ndarray]:
    """gtsam ``GemanMcClure(c)``."""
    c2, x2 = c * c, x * x
    return c2 * c2 / (c2 + x2) ** 2, 0.5 * c2 * x2 / (c2 + x2)


def tukey(x: np.ndarray, c: float) -> tuple[np.ndarray, np.ndarray]:
    """gtsam ``Tukey(c)``."""
    inside = x <= c
    u = 1.0 - (x / c) ** 2
    w = np.where(inside, u * u, 0.0)
    return w, np.where(inside, c * c / 6.0 * (1.0 - u**3), c * c / 6.0)


def welsch(x: np.ndarray, c: float) -> tuple[np.ndarray, np.ndarray]:
    """gtsam ``Welsch(c)``."""
    g = np.exp(-((x / c) ** 2))
    return g, 0.5 * c * c * (1.0 - g)


def m_reweighting(noise: NoiseModel, kernel: Kernel, c: float, block: bool = True) -> Reweight:
    """Per-linearisation IRLS weighting of ``noise`` with ``kernel`` (constant ``c``).

    ``block``: one weight per measurement from the whitened norm of ``e``; otherwise one weight
    per observable from the diagonal of the information.
    """
    info0 = noise.information()

    def weigh(r: np.ndarray) -> Weighting:
        e = r + noise.shift
        if block:
            w, loss = kernel(np.sqrt(mahalanobis2(e, info0)), c)
            w = np.maximum(w, MIN_WEIGHT)
            return Weighting(info0 * w[:, None, None], noise.shift, float(loss.sum()),
                             {"robust_weight": w})
        w, loss = kernel(np.abs(e) * np.sqrt(np.einsum("nii->ni", info0)), c)
        root = np.sqrt(np.maximum(w, MIN_WEIGHT))
        info = info0 * root[:, :, None] * root[:, None, :]
        return Weighting(info, noise.shift, float(loss.sum()), {"robust_weight": w.min(axis=1)})

    return weigh


class MEstimator(RobustEstimator):
    """l2, then one IRLS solve with the class's ``kernel`` (settings section ``section``)."""

    kernel: Kernel = staticmethod(huber)
    section = "huber"
    source = "gtsam 4.3 noiseModel::mEstimator (Zhang, IVC 1997)"

    def _next(self, problem: Problem, solution: Solution, iteration: int) -> Update | None:
        if iteration > 0:
            return None
        s = getattr(self.settings_, self.section)
        weigh = m_reweighting(problem.apriori, type(self).kernel, s.c, s.block)
        return Update(problem.apriori, reweight=weigh, info={"kernel": self.name, "c": s.c})

    def _observe(self, solution: Solution, update: Update) -> None:
        w = solution.weighting.extra["robust_weight"]
        update.labels = (w < 0.5).astype(np.int64)
        update.info.update(n_clusters=2, counts=[int((w >= 0.5).sum()), int((w < 0.5).sum())])


class Huber(MEstimator):
    name, section = "huber", "huber"
    family = "extended"
    description = ("Huber M-estimator (IRLS on each measurement's whitened error), from the l2 "
                   "or wls start")
    kernel = staticmethod(huber)


class Cauchy(MEstimator):
    name, section = "cauchy", "cauchy"
    family = "extended"
    description = "Cauchy M-estimator (IRLS, k = 2.3849), from the l2 or wls start"
    kernel = staticmethod(cauchy)


class GemanMcClure(MEstimator):
    name, section = "geman-mcclure", "geman_mcclure"
    family = "extended"
    description = "Geman-McClure M-estimator (IRLS), from the l2 or wls start"
    kernel = staticmethod(geman_mcclure)


class Tukey(MEstimator):
    name, section = "tukey", "tukey"
    family = "extended"
    description = ("Tukey biweight M-estimator (IRLS, zero weight beyond c), from the l2 or wls "
                   "start")
    kernel = staticmethod(tukey)


class Welsch(MEstimator):
    name, section = "welsch", "welsch"
    family = "extended"
    description = "Welsch M-estimator (IRLS), from the l2 or wls start"
    kernel = staticmethod(welsch)
