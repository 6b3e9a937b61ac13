"""One batch problem per collect: layout, measurement model, normal-equation pattern, backend.

Built once from the observation table; every estimator then only changes the noise model (and
per-linearisation re-weighting) and calls :meth:`Problem.solve`.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from bcead.core.assemble import NormalEquations
from bcead.core.layout import build_layout
from bcead.core.linearization import make_model
from bcead.core.noise import NoiseModel, gaussian_weighting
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
        See :mod:`bcead.core.layout`, :mod:`~bcead.core.linearization`, :mod:`~bcead.core.assemble`,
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
        self.backend = make_backend(settings.solver.backend, self.normal, ordering,
                                    settings.solver.factorization)
        self.apriori = self.model.apriori_noise()
        self._table = table

    def initial_state(self) -> np.ndarray:
        """Start of the first solve (paper: nominal point; standard: SPP / table)."""
        return self.model.initial_state()

    def spp_state(self) -> np.ndarray:
        """The state at the per-epoch weighted least-squares positions
        (:func:`bcead.model.spp.solve_spp` of the table, RTKLIB's weighting, every epoch that
        has a solution: no chi-square or GDOP rejection); clocks and offsets as
        :meth:`~bcead.core.linearization.StandardModel.state_at` sets them; an epoch without
        one keeps the initial state's position."""
        from bcead.model.settings import SppSettings
        from bcead.model.spp import solve_spp  # as the standard model's start

        lay = self.layout
        spp = solve_spp(self._table, SppSettings(chi2_alpha=None, max_gdop=np.inf))
        key = pd.MultiIndex.from_arrays([lay.week, np.round(lay.tow, 6)])
        spp = spp.set_index([spp["week"].astype(np.int64), np.round(spp["tow"], 6)])
        found = spp.reindex(key)[["x", "y", "z"]].to_numpy(dtype=float)
        positions = self.trajectory(self.initial_state())[["x", "y", "z"]].to_numpy().copy()
        good = np.all(np.isfinite(found), axis=1)
        positions[good] = found[good]
        return self.model.state_at(positions)

    def evaluate(self, x: np.ndarray, noise: NoiseModel) -> Solution:
        """The :class:`Solution` AT ``x`` under ``noise`` (no step: one linearisation)."""
        H, r = self.model.linearize(x)
        w = gaussian_weighting(noise, r)
        prior = self.normal.prior_cost(x)
        return Solution(x, r, H, w, w.cost + prior, [w.cost + prior], 1, prior_cost=prior)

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
        (the others fall back to the random walk), the records used, the constants (gyro bias,
        odometer scale, lever arm) and the median grade at ``x``."""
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
            **{name: float(x[lay.constant_col(name)]) for name in lay.constants},
            "median_grade": float(np.median(states[:, lay.state_names.index("grade")]))})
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
