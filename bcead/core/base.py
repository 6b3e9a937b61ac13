"""The robust-estimation loop every estimator shares: solve -> residuals -> reweight -> re-solve.

:class:`RobustEstimator.fit` builds the :class:`~bcead.core.problem.Problem`, solves it with the
a-priori noise (the l2 iteration 0), then, from the start the ``start`` setting names (``l2``:
that solution; ``wls``: the per-epoch single point positions, :meth:`Problem.spp_state`), asks
the hook :meth:`RobustEstimator._next` for the noise model (and optional per-linearisation
re-weighting) of the next solve until it returns None or :meth:`RobustEstimator._stop` says so
AND the robust iterations have settled (:meth:`RobustEstimator._settled`: the positions' steps
between iterations and the distance to the fixed point they imply below
``solver.outer_step_tol_m``). Subclasses override one or two hooks (scikit-learn's
``BaseMixture`` pattern, style-by-example.md).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from time import perf_counter

import numpy as np
import pandas as pd

from bcead.core.noise import NoiseModel, inverse_spd, logdet
from bcead.core.problem import Problem
from bcead.core.result import TABLE_ATTRS, FitResult
from bcead.core.settings import CoreSettings
from bcead.core.solve import Reweight, Solution, StepMonitor
from bcead.runs import MEASUREMENTS
from bcead.timing import recording, stage

log = logging.getLogger(__name__)

STAGES = ("residuals", "features", "clustering", "solve")


@dataclass
class Update:
    """What the next solve uses: ``noise``, optional ``reweight``, optional ``start`` state, the
    per-measurement ``labels`` (cluster or component, -1 none), model summary ``info`` and the
    wall ``times`` (s) of the stages that produced it."""

    noise: NoiseModel
    reweight: Reweight | None = None
    start: np.ndarray | None = None
    labels: np.ndarray | None = None
    info: dict = field(default_factory=dict)
    times: dict = field(default_factory=dict)


class RobustEstimator:
    """Base of the five estimators: the a-priori (l2) solve followed by robust iterations.

    Parameters
    ----------
    settings : Settings
        The configuration (:class:`bcead.settings.Settings`; :func:`bcead.estimators.make`
        gives the defaults); stored unchanged, used by :meth:`fit`.

    Attributes
    ----------
    trajectory_ : DataFrame
        ``week, tow, x, y, z, clock`` per epoch (ECEF m; clock m).
    history_ : list of dict
        Per iteration (0 = l2): cost, linearisations (and the Aitken extrapolations among
        them) of its solve, whether that solve converged, n_clusters, weights, means,
        covariances, counts, selected features, n_downweighted, wall ``time_s`` per stage and
        the finer ``profile_s`` (wall and CPU seconds per :func:`bcead.timing.stage` of the
        iteration); entry 0 also the ``start`` and its ``start_cost`` (a-priori noise), robust
        iterations their ``step_m`` (largest epoch position change from the previous
        iteration's state) and ``distance_m`` (to the fixed point,
        :class:`~bcead.core.solve.StepMonitor`). The model of entry k is the one its solve used
        (fitted on the residuals of iteration k - 1).
    converged_ : bool
        Every solve converged and, for an estimator with an outer loop (``outer_loop``), the
        robust iterations settled (:meth:`_settled`).
    measurements_ : DataFrame
        Per measurement: epoch, time, sat, residuals at the first and final iteration, metadata,
        first and final label, a-priori and final sigmas and offsets, weight, down-weight flag.
    problem_ : Problem
        The batch problem (layout, model, solver).
    l2_solution_, solution_ : Solution
        The first (a-priori noise) and the final solve: state, raw residuals, weighting.
    result_ : FitResult
        All of it as the commands write it (:mod:`bcead.runs`).
    """

    name = "robust"
    family = "extended"
    """``paper`` (the paper's five) or ``extended`` (the estimators beyond the paper)."""
    description = ""
    """One line: what the estimator does (README and --help tables)."""
    source = ""
    """Literature source of the method."""
    outer_loop = False
    """Whether the robust iterations repeat until a fixed point (GNC, self-tuning): their stop
    then also needs :meth:`_settled`."""
    outer_extrapolate = False
    """Whether the robust iterations may jump to the limit of their steps (:meth:`_outer_jump`;
    the self-tuning mixtures, whose refit / re-solve alternation converges linearly)."""

    def __init__(self, settings: CoreSettings | None = None):
        self.settings = settings

    # -- hooks -------------------------------------------------------------------------------
    def _next(self, problem: Problem, solution: Solution, iteration: int) -> Update | None:
        """Noise model of robust iteration ``iteration + 1`` (None: stop). Default: l2 only."""
        return None

    def _observe(self, solution: Solution, update: Update) -> None:
        """Inspect a robust solve before it is recorded (may fill ``update.labels/info``)."""

    def _stop(self, history: list[dict]) -> bool:
        """Whether to stop after the latest solve (checked after every robust iteration)."""
        return False

    def _reference_variance(self, problem: Problem) -> np.ndarray:
        """(N,) code variance the down-weight flag compares the final one with (a-priori)."""
        return problem.apriori.cov[:, 0, 0]

    # -- the loop ----------------------------------------------------------------------------
    def fit(self, table: pd.DataFrame) -> RobustEstimator:
        """Estimate the trajectory of ``table`` (an observation table, :mod:`bcead.obs`)."""
        if self.settings is None:
            raise ValueError(f"{type(self).__name__} needs its settings (bcead.settings.Settings); "
                             "bcead.estimators.make(name) gives the defaults")
        self.settings_ = self.settings
        self.table_attrs_ = {k: v for k, v in table.attrs.items() if k in TABLE_ATTRS}
        with recording() as profile:
            t0 = perf_counter()
            with stage("setup"):
                problem = Problem(table, self.settings_)
            self.problem_ = problem
            setup = perf_counter() - t0
            with stage("solve"):
                solution = problem.solve(problem.initial_state(), problem.apriori)
        times = {"residuals": 0.0, "features": 0.0, "clustering": 0.0,
                 "solve": perf_counter() - t0 - setup}
        self.l2_solution_ = solution
        self._labels_first = self._labels_final = None
        self.history_ = [self._entry(0, solution, None, times)]
        self.history_[0]["time_s"]["setup"] = setup
        self.history_[0]["profile_s"] = profile.as_dict()
        solution = self._start(problem, solution)
        self._outer = StepMonitor(problem.model)
        iteration = 0
        while True:
            with recording() as profile:
                update = self._next(problem, solution, iteration)
                if update is None:
                    break
                start = solution.x if update.start is None else update.start
                t1 = perf_counter()
                previous = solution.x
                with stage("solve"):
                    solution = problem.solve(start, update.noise, update.reweight,
                                             warm=solution)
                update.times["solve"] = perf_counter() - t1
            iteration += 1
            self._observe(solution, update)
            if update.labels is not None:
                self._labels_final = update.labels
                if self._labels_first is None:
                    self._labels_first = update.labels
            entry = self._entry(iteration, solution, update, update.times)
            entry["profile_s"] = profile.as_dict()
            entry["step_m"] = self._outer.add(solution.x - previous)
            entry["distance_m"] = self._outer.distance()
            self.history_.append(entry)
            if self._stop(self.history_) and (not self.outer_loop or self._settled()):
                break
            solution = self._outer_jump(problem, solution, previous)
        self.solution_ = solution
        self.converged_ = bool(all(h["converged"] for h in self.history_)) and \
            (not self.outer_loop or self._outer_converged())
        self.trajectory_ = problem.trajectory(solution.x)
        self.measurements_ = self._measurements(table, problem, self.l2_solution_, solution)
        return self

    def position_covariance(self) -> np.ndarray:
        """(n_epochs, 3, 3) marginal covariance of each epoch's ECEF position at the final
        solution, m^2: the inverse of the final normal matrix (last linearisation and weights,
        priors and motion model included), by selected inversion of its Cholesky factor
        (:mod:`bcead.core.marginals`); computed once, on first use."""
        if getattr(self, "_position_cov", None) is None:
            from bcead.core.assemble import LinearSystem
            from bcead.core.marginals import epoch_position_covariance

            problem, sol = self.problem_, self.solution_
            w = sol.weighting
            values = problem.normal.matrix(LinearSystem(sol.H, w.effective(sol.r), w.info,
                                                        sol.x))
            ordering = problem.layout.ordering(problem.settings.solver.ordering)
            try:
                self._position_cov = epoch_position_covariance(problem.normal, values, ordering)
            except ArithmeticError:      # a final normal matrix that is not positive definite
                log.warning("%s: the final normal matrix is not positive definite: no position "
                            "covariance (NaN)", self.name)
                self._position_cov = np.full((problem.layout.n_epochs, 3, 3), np.nan)
        return self._position_cov

    @property
    def result_(self) -> FitResult:
        """The fit as a :class:`~bcead.core.result.FitResult` (what the commands write)."""
        lay = self.problem_.layout
        layout = {"n_measurements": lay.n_meas, "n_epochs": lay.n_epochs,
                  "n_ambiguities": lay.n_amb, "observables": lay.dim,
                  "systems": list(lay.systems), "state": list(lay.state_names)}
        motion = self.problem_.motion_summary(self.solution_.x)
        return FitResult(self.name, self.settings_.to_dict(), layout, motion, self.history_,
                         self.trajectory_, self.measurements_,
                         bool(getattr(self, "converged_", True)), self.table_attrs_,
                         self.position_covariance())

    def _start(self, problem: Problem, l2: Solution) -> Solution:
        """The solution the robust iterations start from (``start``): the l2 solution or the
        state at the per-epoch single point positions, with its cost under the a-priori noise
        (recorded in the l2 entry of the history as ``start`` and ``start_cost``)."""
        start = l2 if self.settings_.start == "l2" else \
            problem.evaluate(problem.spp_state(), problem.apriori)
        self.history_[0].update(start=self.settings_.start, start_cost=start.cost)
        return start

    def _settled(self) -> bool:
        """Whether the robust iterations have converged in position: the last iteration's
        largest epoch step and the distance to the fixed point that the contraction of the last
        steps implies are within ``solver.outer_step_tol_m`` (None: always), or the last two
        steps are within the solves' own precision (``solver.step_tol_m``: below it a step is
        the solves' stopping noise, not a contraction to measure; after an extrapolation, times
        the tail ``q / (1 - q)`` of the rate it jumped with)."""
        solver = self.settings_.solver
        tol = solver.outer_step_tol_m
        if tol is None or self._outer.distance() <= tol:
            return True
        floor, outer = solver.step_tol_m, self._outer
        tail = max(1.0, outer.rate_floor / (1.0 - outer.rate_floor))  # after a jump: its rate
        return floor is not None and len(outer.steps) >= 2 and \
            max(outer.steps[-2:]) * tail <= floor

    def _outer_jump(self, problem: Problem, solution: Solution, previous: np.ndarray
                    ) -> Solution:
        """Aitken's extrapolation of the robust iterations (``outer_extrapolate`` and
        ``solver.extrapolate``): when the positions' steps between iterations shrink by a
        steady factor ``q`` (:meth:`StepMonitor.steady_rate`, the linear regime of a
        contraction), the next iteration starts from their limit ``x + step q / (1 - q)``.
        No objective decides (a refit's own tolerance exceeds the objective's change there);
        the iterations go on from the jump and their distance keeps ``q`` as a floor."""
        if not (self.outer_extrapolate and self.settings_.solver.extrapolate):
            return solution
        rate = self._outer.steady_rate()
        if rate is None:
            return solution
        self._outer.restart(rate)
        self.history_[-1]["outer_extrapolated"] = True
        x = solution.x + (solution.x - previous) * (rate / (1.0 - rate))
        return problem.evaluate(x, problem.apriori)

    def _outer_converged(self) -> bool:
        """Whether the robust iterations ended at their fixed point (default :meth:`_settled`)."""
        return self._settled()

    def _entry(self, iteration: int, sol: Solution, update: Update | None, times: dict) -> dict:
        info = {} if update is None else dict(update.info)
        info.setdefault("n_clusters", None)
        for key in ("weights", "means", "covariances", "counts", "selected"):
            info.setdefault(key, None)
        flags = self._downweighted(sol)
        nll = sol.cost - 0.5 * float(logdet(sol.weighting.info).sum())
        return {"iteration": iteration, "cost": sol.cost, "nll": nll,
                "linearizations": sol.linearizations, "extrapolations": sol.extrapolations,
                "converged": sol.converged, **info, "n_downweighted": int(flags.sum()),
                "time_s": {s: float(times.get(s, 0.0)) for s in STAGES}}

    def _final_variances(self, sol: Solution) -> np.ndarray:
        return np.einsum("nii->ni", inverse_spd(sol.weighting.info))

    def _downweighted(self, sol: Solution) -> np.ndarray:
        ratio = self.settings_.diagnostics.downweight_ratio
        ref = self._reference_variance(self.problem_)
        return self._final_variances(sol)[:, 0] > ratio**2 * ref

    def _measurements(self, table: pd.DataFrame, problem: Problem, first: Solution,
                      final: Solution) -> pd.DataFrame:
        lay, model = problem.layout, problem.model
        sub = table.iloc[lay.rows]
        n = lay.n_meas
        nan = np.full(n, np.nan)

        def col(arr: np.ndarray, j: int) -> np.ndarray:
            return arr[:, j] if arr.shape[1] > j else nan

        apri = problem.apriori.sigmas()
        fin = np.sqrt(self._final_variances(final))
        labels_first = self._labels_first if self._labels_first is not None else \
            np.full(n, -1)
        labels_final = self._labels_final if self._labels_final is not None else \
            np.full(n, -1)
        shift = final.weighting.shift
        columns = {
            "epoch": sub["epoch"].to_numpy(), "week": sub["week"].to_numpy(),
            "tow": sub["tow"].to_numpy(), "sat": sub["sat"].to_numpy(),
            "code_residual_first": col(first.r, 0), "phase_residual_first": col(first.r, 1),
            "code_residual_final": col(final.r, 0), "phase_residual_final": col(final.r, 1),
            "elevation": model.elevation, "azimuth": model.azimuth, "snr": model.snr,
            "label_first": labels_first.astype(np.int64),
            "label_final": labels_final.astype(np.int64),
            "code_sigma_apriori": col(apri, 0), "phase_sigma_apriori": col(apri, 1),
            "code_sigma_final": col(fin, 0), "phase_sigma_final": col(fin, 1),
            "code_offset_final": col(shift, 0), "phase_offset_final": col(shift, 1),
            "weight": apri[:, 0] ** 2 / fin[:, 0] ** 2,
            "downweighted": self._downweighted(final),
        }
        return pd.DataFrame({name: columns[name] for name in MEASUREMENTS})
