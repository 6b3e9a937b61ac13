"""Linear backends and the Gauss-Newton / Levenberg-Marquardt loop shared by every estimator.

The ``sparse`` backend factors the fixed-pattern normal matrix with CHOLMOD (cvxopt): symbolic
analysis once per problem with the layout's ordering, numeric refactorisation per solve. The
``gtsam`` backend (:mod:`bcead.core.gtsam_backend`) eliminates the same linearisation as gtsam
JacobianFactors; both are interchangeable under :func:`gauss_newton`.

Convergence follows gtsam's ``checkConvergence`` (absolute or relative cost decrease below the
tolerances). With a fixed noise model the loop may stop one factorisation early: after an
undamped step it stops when the step changed no range's linearisation by more than
``solver.linearization_tol_m`` (``|dp|^2 / 2 r``; 0 for the linear paper model), or when one more
step, solved for the NEW gradient with the LAST factor, predicts a decrease below the
tolerances.

A RE-WEIGHTED solve (IRLS, max-mixtures) converges only linearly, so a small cost decrease says
little about how far the answer still is from the minimum. It stops when the cost test holds AND
the position has converged (:class:`StepMonitor`): the largest epoch position step of the last
undamped step, and the distance to the fixed point that the contraction of the last steps
implies, are both below ``solver.step_tol_m`` (``None``: the cost test alone, gtsam's LM and the
authors' stop). Cheaper steps that keep the IRLS path: Aitken's jump to the limit once the steps
shrink by a steady factor (``solver.extrapolate``), and near the limit steps with the last
factor (``solver.reuse_factor``, :meth:`SparseBackend.chord`); a cost rise within the rounding of
the residuals (:func:`_cost_noise`) does not reject a re-weighted step.
"""

from __future__ import annotations

import itertools
import logging
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from cvxopt import cholmod, matrix, spmatrix

from bcead.core import compiled
from bcead.core.assemble import LinearSystem, NormalEquations
from bcead.core.noise import NoiseModel, Weighting, gaussian_weighting, weighted_residual
from bcead.core.settings import SolverSettings

log = logging.getLogger(__name__)

FACTORIZATIONS = {"simplicial": 0, "auto": 1, "supernodal": 2}
"""``solver.factorization`` -> CHOLMOD's ``supernodal`` option (cvxopt ``cholmod.options``)."""
ROUNDING = 1e-11
"""A cost increase below this fraction of the cost is rounding: the solve has converged."""
STEADY_RATIOS, STEADY_SPREAD = 3, 0.02
"""Aitken's extrapolation needs this many consecutive step ratios within this spread."""
MIN_RATE, MAX_RATE = 0.5, 0.98
"""Extrapolate only between these rates (faster: little to gain; slower: a factor over 50, the
steps of an iteration that drifts along a flat direction rather than contracting)."""
CHORD_DISTANCE_M = 1.0
"""Steps with an old factor only this close to the fixed point (the contraction's estimate):
there the weights hardly change, and the path, hence the minimum a non-convex kernel reaches,
stays the IRLS one (on replayed drive 2 lq Geman-McClure ends 1 mm from plain IRLS's)."""
NOISE = 1e-10
"""Below this fraction of the cost a rise is rounding: it does not reject an undamped
re-weighted step, whose convergence the step criterion judges instead (:func:`_cost_noise`)."""
RESIDUAL_ROUNDING_M = 1e-7
"""Rounding of a residual ``h(x) - z`` with ranges of 2e7 m in double precision (~1e-8 m), ten
times: the cost then carries up to this times ``|W e|`` of rounding (:func:`_cost_noise`)."""
NO_RATE_FRACTION = 0.01
"""Before two undamped steps give a contraction rate, a step counts as converged only below this
fraction of ``step_tol_m`` (a rate below 0.99 then bounds the distance left by the tolerance)."""

Reweight = Callable[[np.ndarray], Weighting]
"""Maps the raw residual ``h(x) - z`` (N, d) to the weighting of that linearisation."""


class SparseBackend:
    """CHOLMOD on the fixed pattern; the symbolic analysis is reused for every factorisation."""

    name = "sparse"

    def __init__(self, normal: NormalEquations, ordering: np.ndarray | None,
                 factorization: str = "supernodal"):
        self.normal = normal
        self._supernodal = FACTORIZATIONS[factorization]
        self._A = spmatrix(1.0, matrix(normal.I), matrix(normal.J), (normal.n, normal.n))
        if not (np.array_equal(np.asarray(self._A.I).ravel(), normal.I)
                and np.array_equal(np.asarray(self._A.CCS[0]).ravel()[1:],
                                   np.cumsum(np.bincount(normal.J, minlength=normal.n)))):
            raise RuntimeError("cvxopt reordered the fixed sparsity pattern")
        self._perm = None if ordering is None else matrix(ordering.astype(np.int64))
        self._factor = None
        self._last: LinearSystem | None = None

    def factorize(self, values: np.ndarray) -> None:
        """Numeric factorisation of the matrix with CSC ``values`` (symbolic once)."""
        self._A.V = matrix(values)
        if self._factor is None:
            opts = {} if self._perm is None else {"p": self._perm}
            before = cholmod.options.get("supernodal")
            cholmod.options["supernodal"] = self._supernodal
            try:
                self._factor = cholmod.symbolic(self._A, **opts)
            finally:
                if before is None:
                    del cholmod.options["supernodal"]
                else:
                    cholmod.options["supernodal"] = before
        cholmod.numeric(self._A, self._factor)

    def back_substitute(self, rhs: np.ndarray) -> np.ndarray:
        b = matrix(rhs)
        cholmod.solve(self._factor, b)
        return np.asarray(b).ravel()

    def solve(self, system: LinearSystem) -> np.ndarray:
        """Step ``delta`` of the damped normal equations; raises ArithmeticError if not SPD."""
        values, rhs = self.normal.assemble(system)
        self.factorize(values)
        self._last = system
        return self.back_substitute(rhs)

    def chord(self, system: LinearSystem) -> np.ndarray:
        """The step for the gradient of ``system`` with the LAST factor (the chord method: its
        matrix is the previous linearisation's, no factorisation)."""
        return self.back_substitute(self.normal.gradient(system))

    def predicted_decrease(self, system: LinearSystem) -> float:
        """Cost decrease of one more step at ``system`` solved with the LAST factor."""
        last = self._last
        rhs = self.normal.gradient(LinearSystem(last.H, system.e, last.info, system.x))
        return 0.5 * float(self.back_substitute(rhs) @ rhs)


def make_backend(name: str, normal: NormalEquations, ordering: np.ndarray | None,
                 factorization: str = "supernodal"):
    """``sparse`` (CHOLMOD, ``factorization`` one of :data:`FACTORIZATIONS`) or ``gtsam``
    (JacobianFactor graph) linear backend."""
    if name == "gtsam":
        from bcead.core.gtsam_backend import GtsamBackend

        return GtsamBackend(normal, ordering)
    return SparseBackend(normal, ordering, factorization)


class StepMonitor:
    """Largest epoch position step of each undamped Gauss-Newton step and the distance to the
    fixed point they imply.

    A linearly convergent iteration with contraction rate ``q`` has ``s q / (1 - q)`` left after
    a step of size ``s`` (the geometric tail of the steps to come). ``q`` is estimated as the
    larger of the last two step ratios (one ratio alone can dip below the true rate); with a
    ratio >= 1 the iteration is not contracting and the distance is infinite.
    """

    def __init__(self, model):
        self.n_epochs, self.n_state = model.layout.n_epochs, model.layout.n_state
        self.steps: list[float] = []
        self.rate_floor = 0.0

    def restart(self, rate: float = 0.0) -> None:
        """Forget the steps after a jump that is not an iteration step; the iteration's
        contraction ``rate`` before it stays a floor of the rate (the first steps after a jump
        shrink faster than the iteration contracts)."""
        self.steps = []
        self.rate_floor = max(self.rate_floor, rate)

    def steady_rate(self) -> float | None:
        """The contraction rate when the last :data:`STEADY_RATIOS` step ratios agree within
        :data:`STEADY_SPREAD` and lie in ``[MIN_RATE, MAX_RATE]`` (the linear regime where the
        steps shrink by one factor: Aitken's extrapolation is then accurate); else None."""
        s = self.steps[-STEADY_RATIOS - 1:]
        if len(s) <= STEADY_RATIOS or min(s[:-1]) <= 0.0:
            return None
        ratios = np.array(s[1:]) / np.array(s[:-1])
        if ratios.max() - ratios.min() > STEADY_SPREAD or not \
                MIN_RATE <= ratios.min() <= ratios.max() <= MAX_RATE:
            return None
        return float(np.median(ratios))

    def size(self, delta: np.ndarray) -> float:
        """The largest epoch position step of ``delta``, m."""
        return float(np.sqrt(compiled.largest_step(delta, self.n_epochs, self.n_state)))

    def add(self, delta: np.ndarray) -> float:
        """Record an undamped step; its largest epoch position step, m."""
        step = self.size(delta)
        self.steps.append(step)
        return step

    def distance(self) -> float:
        """Bound on the distance left to the fixed point, m (at least the last step)."""
        s = self.steps
        if not s:
            return np.inf
        if s[-1] == 0.0:
            return 0.0
        last = s[-3:]
        ratios = [b / a if a > 0 else np.inf for a, b in itertools.pairwise(last)]
        if not ratios:
            return s[-1] / NO_RATE_FRACTION
        rate = max(*ratios, self.rate_floor)
        return np.inf if rate >= 1.0 else s[-1] * max(1.0, rate / (1.0 - rate))


@dataclass
class Solution:
    """Result of one solve: state ``x``, raw residual ``r`` (N, d) and Jacobian ``H`` at ``x``,
    the final ``weighting``, total ``cost`` (measurements + priors) and its ``prior_cost``
    part, cost per accepted step, linearisation count, the last undamped position ``step_m``
    and the ``distance_m`` to the fixed point it implies (re-weighted solves; NaN otherwise)."""

    x: np.ndarray
    r: np.ndarray
    H: np.ndarray
    weighting: Weighting
    cost: float
    costs: list = field(default_factory=list)
    linearizations: int = 0
    converged: bool = False
    prior_cost: float = float("nan")
    step_m: float = float("nan")
    distance_m: float = float("nan")
    extrapolations: int = 0
    factorizations: int = 0


def gauss_newton(model, normal: NormalEquations, backend, x0: np.ndarray, noise: NoiseModel,
                 settings: SolverSettings, reweight: Reweight | None = None,
                 linearization: tuple[np.ndarray, np.ndarray] | None = None,
                 prior: float | None = None) -> Solution:
    """Minimise the total cost from ``x0``; ``reweight`` (if given) re-weights every linearisation.

    Gauss-Newton steps; a step that raises the cost is retried with LM damping ``lam I``
    (``lambda_initial``, times ``lambda_factor``, up to ``lambda_max``), as gtsam's LM does.
    ``linearization``, ``prior``: the ``(H, r)`` and prior cost already known at ``x0`` (a warm
    start), not recomputed. A re-weighted solve also needs the position to have converged, and
    in its linear regime it may extrapolate (module docstring).
    """
    weigh = reweight or (lambda r: gaussian_weighting(noise, r))

    def evaluate(x: np.ndarray, known=None, prior=None) -> _Point:
        H, r = model.linearize(x) if known is None else known
        w = weigh(r)
        prior = normal.prior_cost(x) if prior is None else prior
        return _Point(x, H, r, w, prior, w.cost + prior)

    here = evaluate(x0, linearization, prior)
    sol = Solution(x0, here.r, here.H, here.w, here.cost, [here.cost], 1)
    lam, tol = 0.0, settings
    monitor = StepMonitor(model) if reweight is not None and tol.step_tol_m is not None \
        else None
    chords = 0   # steps with the current factor since it was made (-1: none allowed now)
    for _ in range(settings.max_iterations):
        system = LinearSystem(here.H, here.w.effective(here.r), here.w.info, here.x, lam)
        chord = monitor is not None and lam == 0.0 and 0 < chords <= tol.reuse_factor and \
            hasattr(backend, "chord") and monitor.distance() <= CHORD_DISTANCE_M
        try:
            delta = backend.chord(system) if chord else backend.solve(system)
        except ArithmeticError:
            delta = None
        sol.factorizations += 0 if chord else 1
        if delta is not None:
            new = evaluate(here.x + delta)
            sol.linearizations += 1
        rise = np.inf if delta is None else new.cost - here.cost
        if (chord and not (rise <= 0.0 or rise <= _cost_noise(here))) or \
                (chord and monitor.steps and monitor.size(delta) > monitor.steps[-1]):
            chords = -1   # the old matrix no longer serves: factorise anew
            continue
        chords = chords + 1 if chord else 1
        if not rise <= 0.0 and not (monitor is not None and lam == 0.0 and
                                    rise <= _cost_noise(here)):
            if monitor is None and lam == 0.0 and rise <= ROUNDING * abs(here.cost):
                sol.converged = True  # no decrease left at double precision
                break
            lam = settings.lambda_initial if lam == 0.0 else lam * settings.lambda_factor
            if lam > settings.lambda_max:
                log.warning("LM damping above %g: stopping with cost %.6g", settings.lambda_max,
                            here.cost)
                break
            continue
        decrease, undamped = here.cost - new.cost, lam == 0.0
        here, lam = new, 0.0
        sol.costs.append(here.cost)
        small = decrease <= tol.absolute_tol or \
            decrease <= tol.relative_tol * abs(here.cost + decrease)
        if monitor is not None:
            if undamped:
                sol.step_m = monitor.add(delta)
                sol.distance_m = monitor.distance()
            if small and undamped and sol.distance_m <= tol.step_tol_m:
                sol.converged = True
                break
            if undamped and tol.extrapolate:
                here = _extrapolate(here, delta, monitor, evaluate, sol)
            continue
        if small:
            sol.converged = True
            break
        if reweight is None and lam == 0.0 and \
                model.linearization_error(delta) <= settings.linearization_tol_m:
            sol.converged = True  # the undamped step solved the (numerically) linear problem
            break
        if reweight is None:
            predicted = backend.predicted_decrease(
                LinearSystem(here.H, here.w.effective(here.r), here.w.info, here.x))
            if predicted <= tol.absolute_tol or predicted <= tol.relative_tol * here.cost:
                sol.converged = True
                break
    if monitor is not None and not sol.converged:
        log.warning("re-weighted solve stopped after %d linearisations %.3g m from its minimum "
                    "(last position step %.3g m)", sol.linearizations, sol.distance_m,
                    sol.step_m)
    sol.x, sol.r, sol.H, sol.weighting = here.x, here.r, here.H, here.w
    sol.cost, sol.prior_cost = here.cost, here.prior
    return sol


def _cost_noise(point: _Point) -> float:
    """The rounding a cost at ``point`` may carry: :data:`NOISE` of it, or the residuals'
    rounding (:data:`RESIDUAL_ROUNDING_M`) through the cost's gradient ``|W e|`` in them."""
    we = weighted_residual(point.w.info, point.w.effective(point.r))
    return max(NOISE * abs(point.cost), RESIDUAL_ROUNDING_M * float(np.sqrt(np.sum(we * we))))


@dataclass(frozen=True)
class _Point:
    """A state with its linearisation, weighting, prior cost and total cost."""

    x: np.ndarray
    H: np.ndarray
    r: np.ndarray
    w: Weighting
    prior: float
    cost: float


def _extrapolate(here: _Point, delta: np.ndarray, monitor: StepMonitor, evaluate,
                 sol: Solution) -> _Point:
    """Aitken's extrapolation of a linearly converging re-weighted iteration to its limit,
    ``x + delta q / (1 - q)``, when the contraction rate ``q`` of the last steps is steady
    (:meth:`StepMonitor.steady_rate`); kept only if it lowers the cost (one linearisation, no
    factorisation). The iteration goes on from there to the same limit."""
    rate = monitor.steady_rate()
    if rate is None:
        return here
    trial = evaluate(here.x + delta * (rate / (1.0 - rate)))
    sol.linearizations += 1
    monitor.restart(rate)
    if not trial.cost < here.cost:
        return here
    sol.extrapolations += 1
    sol.costs.append(trial.cost)
    return trial
