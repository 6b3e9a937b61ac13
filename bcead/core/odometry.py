"""The odometry factors of ``motion.model: odometry`` (docs/odometry.md).

Between epochs ``k`` and ``k + 1`` covered by the table's odometry (:func:`bcead.odometry.
integrate`: distance ``S``, lateral and vertical motion ``L``, ``V``, heading change ``W``, their
variances), with ``e`` the position change rotated into the local level frame (east, north, up)
of epoch ``k``'s a-priori position and ``h`` the mean of the two headings::

    r_forward  = cos h e_E + sin h e_N - (1 + odo_scale) S sinc(W / 2)
    r_lateral  = -sin h e_E + cos h e_N - 2 sin(dh / 2) lever_arm - L,  dh = heading_k+1 - heading_k
    r_vertical = e_U - grade_k S - V
    r_heading  = heading_k+1 - heading_k - W + gyro_bias dt
    r_grade    = grade_k+1 - phi grade_k,  phi = exp(-dt / tau)

(the grade a first-order Gauss-Markov process of stationary sigma ``s`` and correlation time
``tau``: variance ``s^2 (1 - phi^2)`` per interval).

Nonlinear in the heading: :meth:`OdometryFactors.linearize` gives the residuals and their
Jacobian over the twelve variables a factor touches (:data:`LOCAL`: positions and headings of
both epochs, the grades of both, and the recording's gyro bias, odometer scale and lever arm),
relinearised at every Gauss-Newton step with the ranges. The sparse core adds ``J' W J`` to its
fixed pattern (:meth:`~OdometryFactors.pattern`, :meth:`~OdometryFactors.hessian_values`, one
compiled pass: :func:`bcead.core.compiled.odometry_terms`), the gtsam backend the whitened rows
``W^1/2 J`` as JacobianFactors. ``motion.odometry.kernel`` re-weights each
factor by IRLS on its whitened norm.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from bcead.core import compiled
from bcead.core.frames import level_frames
from bcead.odometry import Increments

LOCAL = ("x_k", "y_k", "z_k", "x_k+1", "y_k+1", "z_k+1", "heading_k", "heading_k+1",
         "odo_scale", "lever_arm", "grade_k", "gyro_bias", "grade_k+1")
"""The variables of one factor, in the order of its Jacobian's columns."""
ROWS = ("forward", "lateral", "vertical", "heading", "grade")
"""The residuals of one factor."""
KERNEL_C = {"huber": 1.345, "cauchy": 2.3849}
KERNEL_CODE = {"none": 0, "huber": 1, "cauchy": 2}
"""The kernels' codes in :func:`bcead.core.compiled.odometry_terms`."""
"""95 %-efficiency constants of the kernels (gtsam 4.3 Huber default; Cauchy as cauchy.c)."""
_TRI_A, _TRI_B = (t.astype(np.int64) for t in np.tril_indices(len(LOCAL)))


def robust_kernel(name: str, x: np.ndarray, c: float) -> tuple[np.ndarray, np.ndarray]:
    """gtsam's ``Huber(c)`` / ``Cauchy(c)`` weight and loss of whitened norms ``x``
    (:mod:`bcead.estimators.m_estimators` has the same functions for the GNSS factors)."""
    if name == "huber":
        inside = x <= c
        return (np.where(inside, 1.0, c / np.where(inside, 1.0, x)),
                np.where(inside, 0.5 * x * x, c * x - 0.5 * c * c))
    c2 = c * c
    return c2 / (c2 + x * x), 0.5 * c2 * np.log1p(x * x / c2)


@dataclass(frozen=True, eq=False)
class OdometryFactors:
    """The odometry factors of the covered intervals and the priors of the model's constants.

    Attributes
    ----------
    first : ndarray of int, (m,)
        Epoch ``k`` of each factor (it links ``k`` and ``k + 1``).
    frames : ndarray, (m, 3, 3)
        East, north, up rows at epoch ``k``'s a-priori position.
    dt : ndarray, (m,)
        Interval length, s.
    delta : ndarray, (m, 4)
        ``S, L, V`` (m), ``W`` (rad).
    variance : ndarray, (m, 5)
        The variance of each row (:data:`ROWS`).
    phi : ndarray, (m,)
        The grade's correlation over the interval, ``exp(-dt / tau)``.
    index : ndarray of int, (m, 13)
        Variable index (in the flat state) of each :data:`LOCAL` column.
    constants, constant_var : ndarray, (3,)
        Variable index and prior variance (about 0) of ``gyro_bias, odo_scale, lever_arm``.
    kernel : str
        ``none``, ``huber`` or ``cauchy``; ``c`` its constant.
    """

    first: np.ndarray
    frames: np.ndarray
    dt: np.ndarray
    delta: np.ndarray
    variance: np.ndarray
    phi: np.ndarray
    index: np.ndarray
    constants: np.ndarray
    constant_var: np.ndarray
    kernel: str = "none"
    c: float = 1.0
    _cache: list = field(default_factory=lambda: [None, None], repr=False)

    linear = False
    """The Hessian changes with the state (the constant-velocity model's does not)."""

    @classmethod
    def build(cls, increments: Increments, layout, positions: np.ndarray,
              constant_var: tuple[float, float, float], grade_process: tuple[float, float],
              kernel: str = "none", c: float | None = None) -> OdometryFactors:
        """The factors of the intervals ``increments`` covers over the ``layout``'s epochs;
        ``positions`` (n_epochs, 3) the a-priori positions, ``constant_var`` the prior
        variances of the gyro bias, odometer scale and lever arm, ``grade_process`` the grade's
        stationary sigma (rad) and correlation time (s)."""
        n_state, names = layout.n_state, layout.state_names
        first = np.flatnonzero(increments.covered)
        base0, base1 = first * n_state, (first + 1) * n_state
        heading, grade = names.index("heading"), names.index("grade")
        bias, scale, lever = (layout.constant_col(n) for n in ("gyro_bias", "odo_scale",
                                                              "lever_arm"))
        one = np.ones_like(first)
        local = [base0 + 0, base0 + 1, base0 + 2, base1 + 0, base1 + 1, base1 + 2,
                 base0 + heading, base1 + heading, scale * one, lever * one, base0 + grade,
                 bias * one, base1 + grade]
        dt = np.diff(layout.t)[first]
        sigma, tau = grade_process
        phi = np.exp(-dt / tau)
        variance = np.column_stack([increments.variance[first], sigma**2 * (1.0 - phi**2)])
        return cls(first=first, frames=level_frames(positions[first]), dt=dt,
                   delta=increments.delta[first], variance=variance, phi=phi,
                   index=np.stack(local, axis=1).astype(np.int64),
                   constants=np.array([bias, scale, lever], dtype=np.int64),
                   constant_var=np.asarray(constant_var, dtype=float), kernel=kernel,
                   c=KERNEL_C.get(kernel, 1.0) if c is None else c)

    @property
    def n(self) -> int:
        return len(self.first)

    def residual_jacobian(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(r (m, 5), J (m, 5, 13))`` of the factors at the flat state ``x``."""
        v = x[self.index]
        d = v[:, 3:6] - v[:, 0:3]
        e = np.einsum("mij,mj->mi", self.frames, d)
        h = 0.5 * (v[:, 6] + v[:, 7])
        cos, sin = np.cos(h), np.sin(h)
        fwd, left = cos * e[:, 0] + sin * e[:, 1], -sin * e[:, 0] + cos * e[:, 1]
        dist, lat, vert, turn = self.delta.T
        half = 0.5 * (v[:, 7] - v[:, 6])             # half the heading change of the states
        chord, sway = np.sinc(turn / (2.0 * np.pi)), 2.0 * np.sin(half)
        r = np.stack([fwd - (1.0 + v[:, 8]) * dist * chord, left - sway * v[:, 9] - lat,
                      e[:, 2] - v[:, 10] * dist - vert,
                      v[:, 7] - v[:, 6] - turn + v[:, 11] * self.dt,
                      v[:, 12] - self.phi * v[:, 10]], axis=1)
        J = np.zeros((self.n, len(ROWS), len(LOCAL)))
        east, north, up = self.frames[:, 0], self.frames[:, 1], self.frames[:, 2]
        along = cos[:, None] * east + sin[:, None] * north
        across = -sin[:, None] * east + cos[:, None] * north
        for row, axis in ((0, along), (1, across), (2, up)):
            J[:, row, 0:3], J[:, row, 3:6] = -axis, axis
        J[:, 0, 6] = J[:, 0, 7] = 0.5 * left
        turning = np.cos(half) * v[:, 9]             # d(sway lever_arm) / d heading_k+1
        J[:, 1, 6], J[:, 1, 7] = -0.5 * fwd + turning, -0.5 * fwd - turning
        J[:, 0, 8] = -dist * chord
        J[:, 1, 9] = -sway
        J[:, 2, 10] = -dist
        J[:, 3, 6], J[:, 3, 7], J[:, 3, 11] = -1.0, 1.0, self.dt
        J[:, 4, 10], J[:, 4, 12] = -self.phi, 1.0
        return r, J

    def linearize(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """``(r, J, W, cost)`` at ``x``: ``W`` the (re-weighted) diagonal information,
        ``cost`` the factors' ``0.5 r' W r`` (or kernel loss) plus the constants' priors (the
        numpy form; the solve path uses :meth:`terms`); ``W`` (m, 5)."""
        r, J = self.residual_jacobian(x)
        info = 1.0 / self.variance
        chi2 = np.sum(r * r * info, axis=1)
        prior = 0.5 * float(np.sum(x[self.constants] ** 2 / self.constant_var))
        if self.kernel == "none":
            W, cost = info, 0.5 * float(np.sum(chi2))
        else:
            weight, loss = robust_kernel(self.kernel, np.sqrt(chi2), self.c)
            W, cost = info * weight[:, None], float(np.sum(loss))
        return r, J, W, cost + prior

    def terms(self, x: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        """``(cost, gradient, Hessian values)`` at ``x`` in one compiled pass
        (:func:`bcead.core.compiled.odometry_terms`, equal to :meth:`linearize`'s numpy form),
        with the constants' priors; the last one is kept (the cost, the assembly and the
        gradient ask at the same state)."""
        key, value = self._cache
        if key is not None and key.shape == x.shape and np.array_equal(key, x):
            return value
        grad = np.zeros(len(x))
        hess = np.empty(self.n * len(_TRI_A) + len(self.constants))
        cost = compiled.odometry_terms(x, self.index, self.frames, self.dt, self.delta,
                                       self.variance, self.phi, KERNEL_CODE[self.kernel],
                                      self.c, _TRI_A, _TRI_B, grad, hess)
        g = x[self.constants]
        cost += 0.5 * float(np.sum(g * g / self.constant_var))
        grad[self.constants] += g / self.constant_var
        hess[self.n * len(_TRI_A):] = 1.0 / self.constant_var
        value = (cost, grad, hess)
        self._cache[:] = [x.copy(), value]
        return value

    def cost(self, x: np.ndarray) -> float:
        """The factors' and the constants' priors' cost at ``x``."""
        return self.terms(x)[0]

    def gradient(self, x: np.ndarray) -> np.ndarray:
        """Gradient ``J' W r`` (IRLS: at fixed weights) plus the priors', over the flat state."""
        return self.terms(x)[1]

    def pattern(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower-triangle ``(rows, cols)`` of the Hessian entries, in the order of
        :meth:`hessian_values` (91 per factor, then the constants' diagonal; duplicates to be
        summed)."""
        a, b = self.index[:, _TRI_A], self.index[:, _TRI_B]
        return (np.concatenate([np.maximum(a, b).ravel(), self.constants]),
                np.concatenate([np.minimum(a, b).ravel(), self.constants]))

    def hessian_values(self, x: np.ndarray) -> np.ndarray:
        """``J' W J`` at ``x`` and the priors' information, in the order of :meth:`pattern`."""
        return self.terms(x)[2]

    def whitened(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(W^1/2 J (m, 5, 13), -W^1/2 r (m, 5))``: the factors as whitened linear rows."""
        r, J, W, _ = self.linearize(x)
        root = np.sqrt(W)
        return root[:, :, None] * J, -root * r

    def linearization_error(self, delta: np.ndarray) -> float:
        """Second-order change of the position residuals caused by the step ``delta`` (m):
        ``S dh^2 / 2 + |dh| |de|`` of the mean heading's step ``dh``."""
        if not self.n:
            return 0.0
        step = delta[self.index]
        dh = 0.5 * np.abs(step[:, 6] + step[:, 7])
        de = np.linalg.norm(step[:, 3:6] - step[:, 0:3], axis=1)
        return float(np.max(np.abs(self.delta[:, 0]) * dh * dh / 2.0 + dh * de))


START_BASELINE_S = 5.0
"""Half-length of the displacements whose directions align the odometry onto the start, s."""
START_WINDOW_S = 15.0
"""Half-length of the window over which those angles are averaged, s."""


def start_headings(increments: Increments, t: np.ndarray, positions: np.ndarray) -> np.ndarray:
    """(n_epochs,) start headings: the integrated turn rate, rotated onto the start trajectory
    ``positions`` by the distance-weighted circular mean over +-:data:`START_WINDOW_S` of the
    angle between its displacements and the odometry's over +-:data:`START_BASELINE_S`."""
    n = len(t)
    turn = np.where(increments.covered, increments.delta[:, 3], 0.0)
    heading = np.concatenate([[0.0], np.cumsum(turn)])
    dist = np.where(increments.covered, increments.delta[:, 0], 0.0)
    mid = 0.5 * (heading[:-1] + heading[1:])
    odo = np.zeros((n, 2))
    odo[1:] = np.cumsum(dist[:, None] * np.stack([np.cos(mid), np.sin(mid)], axis=1), axis=0)
    frame = level_frames(positions[:1])[0]
    gnss = (positions - positions[0]) @ frame[:2].T
    lo = np.searchsorted(t, t - START_BASELINE_S)
    hi = np.searchsorted(t, t + START_BASELINE_S, side="right") - 1
    a, b = gnss[hi] - gnss[lo], odo[hi] - odo[lo]
    angle = np.arctan2(b[:, 0] * a[:, 1] - b[:, 1] * a[:, 0], np.sum(a * b, axis=1))
    z = np.linalg.norm(b, axis=1) * np.exp(1j * angle)
    total = np.concatenate([[0.0], np.cumsum(z)])
    lo = np.searchsorted(t, t - START_WINDOW_S)
    hi = np.searchsorted(t, t + START_WINDOW_S, side="right")
    local = total[hi] - total[lo]
    local = np.where(np.abs(local) > 0, local, total[-1])
    return heading + np.angle(local)
