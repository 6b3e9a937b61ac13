"""Per-epoch estimators: ``wls`` (what a receiver reports) and ``raim-fde`` (its integrity check).

No dynamics and no carrier phase: every epoch is solved on its own by Gauss-Newton over the
core's measurement model (:mod:`bcead.core.linearization`, the configured ``paper`` or ``standard``
mode, built code-only and without a troposphere state) for position, clock and one inter-system
offset per extra system present, with RTKLIB's pntpos code variances (``wls.weighting``,
:func:`bcead.model.spp.code_variance`). The outputs are the batch estimators' (``trajectory_``,
``history_``, ``measurements_``, ``l2_solution_`` = the plain WLS, ``solution_``), with
``problem_.apriori`` the WLS variances, so every table and figure works; an epoch with fewer
measurements than unknowns keeps its start (SPP / table position).

RAIM-FDE, per epoch: the global test compares the weighted squared residuals ``T = sum r^2 /
sigma^2`` with ``chi2inv(1 - raim_fde.false_alarm_probability, n - p)``; while it fails, the
measurement with the largest normalised residual ``|r_i| / sqrt(sigma_i^2 - h_i' N^-1 h_i)`` is
excluded and the epoch re-solved, at most ``raim_fde.max_exclusions`` times and only while the
redundancy stays at least 1. Excluded measurements are the down-weighted ones (weight
:data:`~bcead.estimators.m_estimators.MIN_WEIGHT` in the diagnostics, label 1).
"""

from __future__ import annotations

from time import perf_counter

import numpy as np
import pandas as pd

from bcead.core.base import RobustEstimator, Update
from bcead.core.noise import NoiseModel, Weighting
from bcead.core.problem import Problem
from bcead.core.result import TABLE_ATTRS
from bcead.core.solve import Solution
from bcead.estimators.m_estimators import MIN_WEIGHT
from bcead.estimators.sections import WLSSettings
from bcead.estimators.settings import Settings
from bcead.quantiles import chi2_ppf

RIDGE = 1e-9
"""Damping added to every diagonal of an epoch's normal matrix (m^-2): pins a column no used
measurement observes; it vanishes at the fixed point, so converged solutions are unbiased."""


def per_epoch_settings(settings: Settings) -> Settings:
    """The settings of the per-epoch problem: code only, no troposphere state, no motion."""
    return settings.replace(model={"use_phase": False, "tropo_state": False},
                            motion={"model": "random_walk"})


def wls_variance(problem: Problem, table: pd.DataFrame, how: str) -> np.ndarray:
    """(N,) code variances: RTKLIB pntpos (source variance where given) or the a-priori ones."""
    if how == "apriori":
        return problem.apriori.cov[:, 0, 0].copy()
    from bcead.model.spp import SppSettings, code_variance, model_variance, scaled_noise

    s = scaled_noise(SppSettings(), problem.model.noise_factors[0])   # a combination's noise
    sub = table.iloc[problem.layout.rows]
    elevation = problem.model.elevation
    base = code_variance(elevation, s)
    source = sub["pr_variance"].to_numpy(dtype=float)
    base = np.where(np.isfinite(source) & (source > 0), source, base)
    return base + model_variance(elevation, sub["iono"].to_numpy(dtype=float),
                                 sub["tropo"].to_numpy(dtype=float), s)


class EpochSolver:
    """Vectorised per-epoch weighted Gauss-Newton over a code-only :class:`Problem`."""

    def __init__(self, problem: Problem, variance: np.ndarray, settings: WLSSettings):
        lay = problem.layout
        self.problem, self.variance, self.settings = problem, variance, settings
        self.starts = np.r_[0, np.flatnonzero(np.diff(lay.epoch)) + 1]
        self.system = np.where(lay.isb_col >= 0, lay.isb_col - 3, 0)   # 0 = clock reference
        self.n_systems = len(lay.systems)

    def stack(self, values: np.ndarray) -> np.ndarray:
        """Per-epoch sums of per-measurement ``values`` (N, ...)."""
        return np.add.reduceat(values, self.starts, axis=0)

    def redundancy(self, use: np.ndarray) -> np.ndarray:
        """(E,) used measurements minus unknowns (3 + systems present) per epoch."""
        onehot = (self.system[:, None] == np.arange(self.n_systems)) & use[:, None]
        counts = self.stack(onehot.astype(np.int64))
        return counts.sum(axis=1) - 3 - (counts > 0).sum(axis=1)

    def normal(self, h: np.ndarray, use: np.ndarray) -> np.ndarray:
        """(E, p, p) weighted normal matrices (with :data:`RIDGE`)."""
        w = np.where(use, 1.0 / self.variance, 0.0)
        n = self.stack(w[:, None, None] * h[:, :, None] * h[:, None, :])
        return n + RIDGE * np.eye(h.shape[1])[None]

    def solve(self, states: np.ndarray, use: np.ndarray) -> tuple[np.ndarray, int]:
        """Iterate every solvable epoch from ``states`` (E, p); returns states, linearisations."""
        model, s = self.problem.model, self.settings
        states = states.copy()
        active = self.redundancy(use) >= 0
        w = np.where(use, 1.0 / self.variance, 0.0)
        n_lin = 0
        for _ in range(s.max_iterations):
            H, r = model.linearize(states.ravel())
            n_lin += 1
            h = H[:, 0, :]
            grad = self.stack((w * r[:, 0])[:, None] * h)
            step = -np.linalg.solve(self.normal(h, use), grad[..., None])[..., 0]
            step[~active] = 0.0
            states += step
            active &= np.linalg.norm(step, axis=1) >= s.tolerance_m
            if not active.any():
                break
        return states, n_lin

    def solution(self, states: np.ndarray, use: np.ndarray, n_lin: int) -> Solution:
        """The :class:`Solution` at ``states`` with the excluded rows at :data:`MIN_WEIGHT`."""
        x = states.ravel().copy()
        H, r = self.problem.model.linearize(x)
        info = (np.where(use, 1.0, MIN_WEIGHT) / self.variance)[:, None, None]
        cost = 0.5 * float(np.sum(np.where(use, r[:, 0] ** 2 / self.variance, 0.0)))
        weighting = Weighting(info, np.zeros_like(r), cost, {})
        return Solution(x, r, H, weighting, cost, [cost], n_lin, True)

    def test_statistics(self, states: np.ndarray, use: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray]:
        """(E,) weighted squared residual sums and (N,) normalised residuals (0 if unused)."""
        H, r = self.problem.model.linearize(states.ravel())
        h, e = H[:, 0, :], r[:, 0]
        t = self.stack(np.where(use, e * e / self.variance, 0.0))
        inv = np.linalg.inv(self.normal(h, use))[self.problem.layout.epoch]
        q = self.variance - np.einsum("ni,nij,nj->n", h, inv, h)
        score = np.where(use, np.abs(e) / np.sqrt(np.maximum(q, 1e-12 * self.variance)), 0.0)
        return t, score


class EpochWise(RobustEstimator):
    """Base of the per-epoch estimators: WLS, then the hook :meth:`_exclude` (none here)."""

    source = "RTKLIB pntpos (Takasu); bcead.model.spp"

    def position_covariance(self) -> np.ndarray:
        """(n_epochs, 3, 3) ECEF position covariance of each epoch's own solve, m^2: the
        position block of the inverse of its final weighted normal matrix (excluded rows at
        :data:`~bcead.estimators.m_estimators.MIN_WEIGHT`), as RTKLIB's pntpos reports it."""
        if getattr(self, "_position_cov", None) is None:
            sol = self.solution_
            solver = EpochSolver(self.problem_, 1.0 / sol.weighting.info[:, 0, 0],
                                 self.settings_.wls)
            normal = solver.normal(sol.H[:, 0, :], np.ones(len(sol.r), dtype=bool))
            self._position_cov = np.linalg.inv(normal)[:, :3, :3]
        return self._position_cov

    def fit(self, table: pd.DataFrame) -> EpochWise:
        """Solve every epoch of ``table`` on its own (see the module docstring)."""
        self.settings_ = self.settings if self.settings is not None else Settings()
        self.table_attrs_ = {k: v for k, v in table.attrs.items() if k in TABLE_ATTRS}
        t0 = perf_counter()
        problem = Problem(table, per_epoch_settings(self.settings_))
        variance = wls_variance(problem, table, self.settings_.wls.weighting)
        problem.apriori = NoiseModel.diagonal(variance[:, None])
        self.problem_ = problem
        solver = EpochSolver(problem, variance, self.settings_.wls)
        setup = perf_counter() - t0
        use = np.ones(problem.layout.n_meas, dtype=bool)
        start = problem.initial_state().reshape(problem.layout.n_epochs, -1)
        states, n_lin = solver.solve(start, use)
        sol = solver.solution(states, use, n_lin)
        self.l2_solution_ = sol
        self._labels_first = self._labels_final = None
        self.history_ = [self._entry(0, sol, None, {"solve": perf_counter() - t0 - setup})]
        self.history_[0]["time_s"]["setup"] = setup
        final = self._exclude(solver, states, use)
        if final is not None:
            sol, update = final
            self._labels_first = self._labels_final = update.labels
            self.history_.append(self._entry(1, sol, update, update.times))
        self.solution_ = sol
        self.trajectory_ = problem.trajectory(sol.x)
        self.measurements_ = self._measurements(table, problem, self.l2_solution_, sol)
        return self

    def _exclude(self, solver: EpochSolver, states: np.ndarray, use: np.ndarray
                 ) -> tuple[Solution, Update] | None:
        """The solve after fault exclusion and its history update (None: no such step)."""
        return None


class WLS(EpochWise):
    name = "wls"
    family = "extended"
    description = "per-epoch weighted least squares, code only, no dynamics (a receiver's fix)"


class RAIMFDE(EpochWise):
    name = "raim-fde"
    family = "extended"
    description = ("per-epoch WLS with the chi-square global test, excluding the worst "
                   "measurement until it passes")
    source = "Parkinson and Axelrad, Navigation 1988; RTKLIB pntpos weighting"

    def _exclude(self, solver: EpochSolver, states: np.ndarray, use: np.ndarray
                 ) -> tuple[Solution, Update]:
        s = self.settings_.raim_fde
        t0 = perf_counter()
        epoch = self.problem_.layout.epoch
        use = use.copy()
        n_lin = 0
        failed_first = None
        for round_ in range(s.max_exclusions + 1):
            dof = solver.redundancy(use)
            t, score = solver.test_statistics(states, use)
            limit = chi2_ppf(1.0 - s.false_alarm_probability, np.maximum(dof, 1))
            failed = (dof >= 1) & (t > limit)
            if failed_first is None:
                failed_first = int(failed.sum())
            removable = failed & (dof >= 2)
            if round_ == s.max_exclusions or not removable.any():
                break
            order = np.lexsort((-score, epoch))
            worst = order[np.r_[0, np.flatnonzero(np.diff(epoch[order])) + 1]]
            use[worst[removable[epoch[worst]]]] = False
            states, k = solver.solve(states, use)
            n_lin += k
        sol = solver.solution(states, use, n_lin)
        excluded = ~use
        update = Update(self.problem_.apriori, labels=excluded.astype(np.int64),
                        info={"n_clusters": 2,
                              "counts": [int(use.sum()), int(excluded.sum())],
                              "epochs_failed_before": failed_first,
                              "epochs_failed_after": int(failed.sum()),
                              "false_alarm_probability": s.false_alarm_probability},
                        times={"solve": perf_counter() - t0})
        return sol, update
