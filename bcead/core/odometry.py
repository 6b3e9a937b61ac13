"""The odometry factors of ``motion.model: odometry`` (docs/odometry.md).

Between epochs ``k`` and ``k + 1`` covered by the table's odometry (:func:`bcead.odometry.
integrate`: distance ``S``, lateral and vertical motion ``L``, ``V``, heading change ``W``, their
variances), with ``e`` the position change rotated into the local level frame (east, north, up)
of epoch ``k``'s a-priori position and ``h`` the mean of the two headings::

    r_forward  = cos h e_E + sin h e_N - (1 + odo_scale_k) S sinc(W / 2)
    r_lateral  = -sin h e_E + cos h e_N - 2 sin(W / 2) lever_arm_k - L
    r_vertical = e_U - grade_k S - V
    r_heading  = heading_k+1 - heading_k - W + gyro_bias_k dt

Nonlinear in the heading: :meth:`OdometryFactors.linearize` gives the residuals and their
Jacobian over the twelve variables a factor touches (:data:`LOCAL`), relinearised at every
Gauss-Newton step with the ranges. The sparse core adds ``J' W J`` to its fixed pattern
(:meth:`~OdometryFactors.pattern`, :meth:`~OdometryFactors.hessian_values`), the gtsam backend
the whitened rows ``W^1/2 J`` as JacobianFactors. ``motion.odometry.kernel`` re-weights each
factor by IRLS on its whitened norm.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pymap3d

from bcead.odometry import Increments

LOCAL = ("x_k", "y_k", "z_k", "x_k+1", "y_k+1", "z_k+1", "heading_k", "heading_k+1",
         "odo_scale_k", "lever_arm_k", "grade_k", "gyro_bias_k")
"""The variables of one factor, in the order of its Jacobian's columns."""
ROWS = ("forward", "lateral", "vertical", "heading")
"""The residuals of one factor."""
KERNEL_C = {"huber": 1.345, "cauchy": 2.3849}
"""95 %-efficiency constants of the kernels (gtsam 4.3 Huber default; Cauchy as cauchy.c)."""
_TRI_A, _TRI_B = np.tril_indices(len(LOCAL))


def level_frames(positions: np.ndarray) -> np.ndarray:
    """(N, 3, 3) rows east, north, up (ECEF unit vectors) of the local level frame at each
    ECEF ``position``."""
    lat, lon, _ = pymap3d.ecef2geodetic(positions[:, 0], positions[:, 1], positions[:, 2],
                                        deg=False)
    lat, lon = np.reshape(lat, -1), np.reshape(lon, -1)
    sl, cl, so, co = np.sin(lat), np.cos(lat), np.sin(lon), np.cos(lon)
    zero = np.zeros_like(lat)
    return np.stack([np.stack([-so, co, zero], axis=1),
                     np.stack([-sl * co, -sl * so, cl], axis=1),
                     np.stack([cl * co, cl * so, sl], axis=1)], axis=1)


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
    """The odometry factors of the covered intervals.

    Attributes
    ----------
    first : ndarray of int, (m,)
        Epoch ``k`` of each factor (it links ``k`` and ``k + 1``).
    frames : ndarray, (m, 3, 3)
        East, north, up rows at epoch ``k``'s a-priori position.
    dt : ndarray, (m,)
        Interval length, s.
    delta, variance : ndarray, (m, 4)
        ``S, L, V`` (m), ``W`` (rad) and their variances.
    index : ndarray of int, (m, 12)
        Global variable index of each :data:`LOCAL` column.
    kernel : str
        ``none``, ``huber`` or ``cauchy``; ``c`` its constant.
    """

    first: np.ndarray
    frames: np.ndarray
    dt: np.ndarray
    delta: np.ndarray
    variance: np.ndarray
    index: np.ndarray
    kernel: str = "none"
    c: float = 1.0
    _cache: list = field(default_factory=lambda: [None, None], repr=False)

    linear = False
    """The Hessian changes with the state (the constant-velocity model's does not)."""

    @classmethod
    def build(cls, increments: Increments, t: np.ndarray, positions: np.ndarray,
              n_state: int, cols: dict[str, int], kernel: str = "none",
              c: float | None = None) -> OdometryFactors:
        """The factors of the intervals ``increments`` covers; ``positions`` (n_epochs, 3) the
        a-priori positions, ``cols`` the index of each odometry state in the epoch state."""
        first = np.flatnonzero(increments.covered)
        base0, base1 = first * n_state, (first + 1) * n_state
        local = [base0 + 0, base0 + 1, base0 + 2, base1 + 0, base1 + 1, base1 + 2,
                 base0 + cols["heading"], base1 + cols["heading"], base0 + cols["odo_scale"],
                 base0 + cols["lever_arm"], base0 + cols["grade"], base0 + cols["gyro_bias"]]
        return cls(first=first, frames=level_frames(positions[first]),
                   dt=np.diff(t)[first], delta=increments.delta[first],
                   variance=increments.variance[first],
                   index=np.stack(local, axis=1).astype(np.int64), kernel=kernel,
                   c=KERNEL_C.get(kernel, 1.0) if c is None else c)

    @property
    def n(self) -> int:
        return len(self.first)

    def _values(self, states: np.ndarray) -> np.ndarray:
        """(m, 12) the :data:`LOCAL` variables of every factor."""
        return states.reshape(-1)[self.index]

    def residual_jacobian(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(r (m, 4), J (m, 4, 12))`` at the epoch ``states`` (n_epochs, n_state)."""
        v = self._values(states)
        d = v[:, 3:6] - v[:, 0:3]
        e = np.einsum("mij,mj->mi", self.frames, d)
        h = 0.5 * (v[:, 6] + v[:, 7])
        cos, sin = np.cos(h), np.sin(h)
        fwd, left = cos * e[:, 0] + sin * e[:, 1], -sin * e[:, 0] + cos * e[:, 1]
        dist, lat, vert, turn = self.delta.T
        chord, sway = np.sinc(turn / (2.0 * np.pi)), 2.0 * np.sin(0.5 * turn)
        r = np.stack([fwd - (1.0 + v[:, 8]) * dist * chord, left - sway * v[:, 9] - lat,
                      e[:, 2] - v[:, 10] * dist - vert,
                      v[:, 7] - v[:, 6] - turn + v[:, 11] * self.dt], axis=1)
        J = np.zeros((self.n, 4, len(LOCAL)))
        east, north, up = self.frames[:, 0], self.frames[:, 1], self.frames[:, 2]
        along = cos[:, None] * east + sin[:, None] * north
        across = -sin[:, None] * east + cos[:, None] * north
        for row, axis in ((0, along), (1, across), (2, up)):
            J[:, row, 0:3], J[:, row, 3:6] = -axis, axis
        J[:, 0, 6] = J[:, 0, 7] = 0.5 * left
        J[:, 1, 6] = J[:, 1, 7] = -0.5 * fwd
        J[:, 0, 8] = -dist * chord
        J[:, 1, 9] = -sway
        J[:, 2, 10] = -dist
        J[:, 3, 6], J[:, 3, 7], J[:, 3, 11] = -1.0, 1.0, self.dt
        return r, J

    def linearize(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """``(r, J, W, cost)`` at ``states``: ``W`` (m, 4) the (re-weighted) diagonal
        information, ``cost`` the factors' ``0.5 r' W r`` (or kernel loss); the last one is
        kept (the assembly, gradient and cost ask at the same state)."""
        key, value = self._cache
        if key is not None and key.shape == states.shape and np.array_equal(key, states):
            return value
        r, J = self.residual_jacobian(states)
        info = 1.0 / self.variance
        chi2 = np.sum(r * r * info, axis=1)
        if self.kernel == "none":
            W, cost = info, 0.5 * float(np.sum(chi2))
        else:
            weight, loss = robust_kernel(self.kernel, np.sqrt(chi2), self.c)
            W, cost = info * weight[:, None], float(np.sum(loss))
        value = (r, J, W, cost)
        self._cache[:] = [states.copy(), value]
        return value

    def cost(self, states: np.ndarray) -> float:
        """The factors' cost at ``states``."""
        return self.linearize(states)[3]

    def gradient(self, states: np.ndarray) -> np.ndarray:
        """(n_epochs, n_state) gradient ``J' W r`` (IRLS: at fixed weights)."""
        r, J, W, _ = self.linearize(states)
        local = np.einsum("mai,ma->mi", J, W * r)
        flat = np.bincount(self.index.ravel(), local.ravel(), minlength=states.size)
        return flat.reshape(states.shape)

    def pattern(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower-triangle ``(rows, cols)`` of the Hessian entries, (m * 78,) each, in the order
        of :meth:`hessian_values` (duplicates to be summed)."""
        a, b = self.index[:, _TRI_A], self.index[:, _TRI_B]
        return np.maximum(a, b).ravel(), np.minimum(a, b).ravel()

    def hessian_values(self, states: np.ndarray) -> np.ndarray:
        """``J' W J`` at ``states`` in the order of :meth:`pattern`."""
        _, J, W, _ = self.linearize(states)
        WJ = W[:, :, None] * J
        return np.einsum("mai,maj->mij", J, WJ)[:, _TRI_A, _TRI_B].ravel()

    def whitened(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(W^1/2 J (m, 4, 12), -W^1/2 r (m, 4))``: the factors as whitened linear rows."""
        r, J, W, _ = self.linearize(states)
        root = np.sqrt(W)
        return root[:, :, None] * J, -root * r

    def linearization_error(self, delta: np.ndarray, n_state: int) -> float:
        """Second-order change of the position residuals caused by the step ``delta`` (m):
        ``S dh^2 / 2 + |dh| |de|`` of the mean heading's step ``dh``."""
        if not self.n:
            return 0.0
        step = delta[: self.index.max() + 1][self.index]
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
