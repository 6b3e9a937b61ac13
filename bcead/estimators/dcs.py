"""DCS: dynamic covariance scaling (Agarwal et al. 2013), as gtsam's ``mEstimator.DCS``.

From the start (``start``: the l2 solution or the single point positions), IRLS converged in
position (:mod:`bcead.core.solve`): at EVERY linearisation each measurement's weight is recomputed
from its whitened error under the a-priori model, ``w = (2c / (c + chi2))^2`` when
``chi2 > c`` (gtsam's c is on the squared whitened error; the authors apply it to the
[code, phase] 2-vector with c = 2.5, [BCE] examples/test_gnss_dcs.cpp), and the step minimises
the DCS cost ``sum rho(chi2)`` as gtsam's LM with a Robust noise model does.
"""

from __future__ import annotations

import numpy as np

from bcead.core.base import RobustEstimator, Update
from bcead.core.noise import NoiseModel, Weighting, dcs_loss, dcs_weight, mahalanobis2
from bcead.core.problem import Problem
from bcead.core.solve import Reweight, Solution


def dcs_reweighting(noise: NoiseModel, c: float, block: bool = True) -> Reweight:
    """Per-linearisation DCS weighting of ``noise``.

    ``block``: one weight per measurement from ``e' W e`` (gtsam's Robust on a 2-D factor);
    otherwise one weight per observable (separate 1-D factors), using the diagonal of ``W``.
    """
    info0 = noise.information()

    def weigh(r: np.ndarray) -> Weighting:
        e = r + noise.shift
        if block:
            chi2 = mahalanobis2(e, info0)
            w = dcs_weight(chi2, c)
            info = info0 * w[:, None, None]
            cost = float(dcs_loss(chi2, c).sum())
            return Weighting(info, noise.shift, cost, {"dcs_weight": w})
        chi2 = e * e * np.einsum("nii->ni", info0)
        w = dcs_weight(chi2, c)
        root = np.sqrt(w)
        info = info0 * root[:, :, None] * root[:, None, :]
        cost = float(dcs_loss(chi2, c).sum())
        return Weighting(info, noise.shift, cost, {"dcs_weight": w.min(axis=1)})

    return weigh


class DCS(RobustEstimator):
    """l2, then one IRLS-DCS solve warm-started from it (settings ``dcs``)."""

    name = "dcs"
    family = "paper"
    description = (
        "dynamic covariance scaling of each measurement's whitened error (gtsam's DCS weight), "
        "from the l2 or wls start")
    source = "Agarwal et al., ICRA 2013"

    def _next(self, problem: Problem, solution: Solution, iteration: int) -> Update | None:
        if iteration > 0:
            return None
        s = self.settings_.dcs
        return Update(problem.apriori, reweight=dcs_reweighting(problem.apriori, s.c, s.block),
                      info={"kernel": "dcs", "c": s.c})
