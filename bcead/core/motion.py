"""Motion models between consecutive epoch states (``odometry``: :mod:`bcead.core.odometry`).

``random_walk`` (the authors'): every state ``s_i`` of epoch ``k + 1`` is ``s_i(k) + w`` with
``var(w) = q_i dt``; it lives in :attr:`bcead.core.linearization.Priors.rw_var`.
``constant_velocity``: position and velocity per axis follow a white-noise-acceleration model
(Groves 2013, sec. 14.2.2 and 3.4.3; Bar-Shalom et al. 2001, sec. 6.2.2), the states' random walk
stays on clock, tropo and inter-system offsets. Per axis, with ``r_p = p(k+1) - p(k) - dt v(k)``,
``r_v = v(k+1) - v(k)``:

    cov([r_p, r_v]) = S [[dt^3 / 3, dt^2 / 2], [dt^2 / 2, dt]],   S = acceleration PSD (m^2/s^3)

whose inverse is ``[[12 / dt^3, -6 / dt^2], [-6 / dt^2, 4 / dt]] / S``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ConstantVelocity:
    """White-noise-acceleration factors between consecutive epochs.

    Attributes
    ----------
    pos, vel : ndarray of int, (3,)
        Indices into the epoch state of ``x, y, z`` and ``vx, vy, vz``.
    dt : ndarray, (n_epochs - 1,)
        Time between consecutive epochs, s.
    psd : float
        Acceleration power spectral density per axis, m^2/s^3.
    """

    pos: np.ndarray
    vel: np.ndarray
    dt: np.ndarray
    psd: float

    linear = True
    """The Hessian is constant (the assembly adds it once, with the priors)."""

    def information(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(a, b, c)`` (n_epochs - 1,): the inverse covariance ``[[a, b], [b, c]]`` per axis."""
        dt, s = self.dt, self.psd
        return 12.0 / (s * dt**3), -6.0 / (s * dt**2), 4.0 / (s * dt)

    def sqrt_information(self) -> np.ndarray:
        """(n_epochs - 1, 2, 2) upper ``R`` with ``R' R`` = the inverse covariance (whitening)."""
        a, b, c = self.information()
        r00 = np.sqrt(a)
        r01 = b / r00
        r11 = np.sqrt(c - r01**2)
        out = np.zeros((len(self.dt), 2, 2))
        out[:, 0, 0], out[:, 0, 1], out[:, 1, 1] = r00, r01, r11
        return out

    def residual(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(r_p, r_v)`` (n_epochs - 1, 3) at the epoch ``states`` (n_epochs, n_state)."""
        p, v = states[:, self.pos], states[:, self.vel]
        return p[1:] - p[:-1] - self.dt[:, None] * v[:-1], v[1:] - v[:-1]

    def cost(self, states: np.ndarray) -> float:
        """``0.5 sum r' Q^-1 r`` over epochs and axes."""
        a, b, c = self.information()
        rp, rv = self.residual(states)
        return 0.5 * float(np.sum(a[:, None] * rp**2 + 2.0 * b[:, None] * rp * rv
                                  + c[:, None] * rv**2))

    def gradient(self, states: np.ndarray) -> np.ndarray:
        """(n_epochs, n_state) gradient of :meth:`cost`."""
        a, b, c = self.information()
        rp, rv = self.residual(states)
        wp = a[:, None] * rp + b[:, None] * rv          # Q^-1 r, position row
        wv = b[:, None] * rp + c[:, None] * rv          # velocity row
        grad = np.zeros_like(states)
        grad[1:, self.pos] += wp
        grad[:-1, self.pos] -= wp
        grad[1:, self.vel] += wv
        grad[:-1, self.vel] -= wv + self.dt[:, None] * wp
        return grad

    def hessian_entries(self, n_state: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Lower-triangle ``(rows, cols, values)`` of the (constant) Hessian of :meth:`cost`
        over the global epoch-state variables (duplicates to be summed)."""
        a, b, c = self.information()
        dt = self.dt
        k = np.arange(len(dt)) * n_state
        rows, cols, vals = [], [], []

        def add(row_off, row_state, col_off, col_state, value) -> None:
            rows.append((k + row_off)[:, None] + row_state[None, :])
            cols.append((k + col_off)[:, None] + col_state[None, :])
            vals.append(np.repeat(value[:, None], 3, axis=1))

        p, v, n = self.pos, self.vel, n_state
        add(0, p, 0, p, a)                          # epoch k
        add(0, v, 0, p, a * dt + b)
        add(0, v, 0, v, a * dt**2 + 2.0 * b * dt + c)
        add(n, p, n, p, a)                          # epoch k + 1
        add(n, v, n, p, b)
        add(n, v, n, v, c)
        add(n, p, 0, p, -a)                         # k + 1 (rows) x k (columns)
        add(n, p, 0, v, -(a * dt + b))
        add(n, v, 0, p, -b)
        add(n, v, 0, v, -(b * dt + c))
        return (np.concatenate([r.ravel() for r in rows]),
                np.concatenate([c_.ravel() for c_ in cols]),
                np.concatenate([x.ravel() for x in vals]))
