"""One batch problem per collect: layout, measurement model, normal-equation pattern, backend.

Built once from the observation table; every estimator then only changes the noise model (and
per-linearisation re-weighting) and calls :meth:`Problem.solve`.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from bcead.core.assemble import NormalEquations
from bcead.core.layout import build_layout
from bcead.core.models import make_model
from bcead.core.noise import NoiseModel
from bcead.core.settings import CoreSettings
from bcead.core.solve import Reweight, Solution, gauss_newton, make_backend


class Problem:
    """The shared factor graph of one collect.

    Parameters
    ----------
    table : DataFrame
        Observation table (:mod:`bcead.obs`).
    settings : Settings
        Model, noise, priors and solver settings.

    Attributes
    ----------
    layout, model, normal, backend
        See :mod:`bcead.core.layout`, :mod:`~bcead.core.models`, :mod:`~bcead.core.assemble`,
        :mod:`~bcead.core.solve`.
    apriori : NoiseModel
        The a-priori noise of every measurement.
    """

    def __init__(self, table: pd.DataFrame, settings: CoreSettings):
        self.settings = settings
        self.layout = build_layout(table, settings)
        self.model = make_model(table, self.layout, settings)
        self.normal = NormalEquations(self.layout, self.model.priors)
        ordering = self.layout.ordering(settings.solver.ordering)
        self.backend = make_backend(settings.solver.backend, self.normal, ordering)
        self.apriori = self.model.apriori_noise()

    def initial_state(self) -> np.ndarray:
        """Start of the first solve (paper: nominal point; standard: SPP / table)."""
        return self.model.initial_state()

    def solve(self, x0: np.ndarray, noise: NoiseModel, reweight: Reweight | None = None,
              warm: Solution | None = None) -> Solution:
        """Gauss-Newton / LM from ``x0`` under ``noise`` (or per-linearisation ``reweight``);
        ``warm``: the solution ``x0`` comes from, whose linearisation is reused."""
        linearization, prior = None, None
        if warm is not None and warm.x is x0:
            linearization = (warm.H, warm.r)
            prior = None if np.isnan(warm.prior_cost) else warm.prior_cost
        return gauss_newton(self.model, self.normal, self.backend, x0, noise,
                            self.settings.solver, reweight, linearization, prior)

    def trajectory(self, x: np.ndarray) -> pd.DataFrame:
        """``week, tow, x, y, z, clock`` (ECEF m, clock m) per epoch."""
        return self.model.trajectory(x)

    def motion_summary(self, x: np.ndarray) -> dict:
        """The motion model and, under ``odometry``, how many intervals its factors cover
        (the others fall back to the random walk), the records used and the median of each
        odometry state at ``x`` (except the heading)."""
        lay = self.layout
        summary: dict = {"model": self.settings.motion.model, "intervals": lay.n_epochs - 1}
        motion = self.model.priors.motion
        if self.settings.motion.model != "odometry" or motion is None:
            return summary
        states, _ = self.model.split(x)
        summary.update({
            "odometry_intervals": motion.n,
            "random_walk_intervals": lay.n_epochs - 1 - motion.n,
            "odometry_records": self.model.odometry_records,
            "integration": self.settings.motion.odometry.integration,
            **{f"median_{name}": float(np.median(states[:, lay.state_names.index(name)]))
               for name in ("gyro_bias", "odo_scale", "lever_arm", "grade")}})
        return summary

    def covariance(self, x: np.ndarray, noise: NoiseModel, variables: np.ndarray) -> np.ndarray:
        """Posterior covariance block of ``variables`` (dense; for small problems and tests)."""
        from bcead.core.assemble import LinearSystem

        H, r = self.model.linearize(x)
        values = self.normal.matrix(LinearSystem(H, r, noise.information(), x))
        n = self.normal.n
        dense = np.zeros((n, n))
        dense[self.normal.I, self.normal.J] = values
        dense = dense + np.tril(dense, -1).T
        unit = np.zeros((n, len(variables)))
        unit[variables, np.arange(len(variables))] = 1.0
        return np.linalg.solve(dense, unit)[variables]
