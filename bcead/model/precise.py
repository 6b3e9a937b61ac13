"""Precise (SP3) ephemerides: polynomial interpolation of positions, linear clocks.

Positions: Neville's algorithm over ``n_points`` (default 10) tabulated epochs around the query,
after rotating every tabulated ECEF position into the ECEF axes of the query time. In those axes
the orbit is smooth (it is an inertial trajectory), so a 10-point fit over 15-minute epochs is
good to the millimetre level. The velocity is the derivative of the same polynomial, brought back
to the rotating frame with ``v = v_inertial - w x r``.

Clocks: linear interpolation between the two bracketing epochs (IGS clocks at 15 min are not
smooth enough for a higher order); a query needs both clocks present. IGS clocks exclude the
periodic relativistic term, so it is returned separately, computed from position and velocity
(``-2 r.v / c^2``). ``tgd`` is 0: precise clocks refer to the P1/P2 ionosphere-free combination,
and the code biases come from DCB files (see :mod:`bcead.model.build`).

Positions refer to the satellite centre of mass (IGS convention), not the antenna phase centre.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from bcead.constants import OMEGA_E
from bcead.io.sp3 import PreciseOrbitData
from bcead.model.state import SatState, invalid_state, relativity_from_state

__all__ = ["PreciseEphemeris", "neville"]


class PreciseEphemeris:
    """Satellite states from a :class:`~bcead.io.sp3.PreciseOrbitData`.

    Parameters
    ----------
    sp3 : PreciseOrbitData
        The SP3 content.
    n_points : int, default=10
        Number of tabulated epochs per position interpolation (polynomial degree + 1).
    """

    clock_reference = "precise"

    def __init__(self, sp3: PreciseOrbitData, *, n_points: int = 10):
        if len(sp3.t) < n_points:
            n_points = len(sp3.t)
        self.source = sp3.source
        self.sp3 = sp3
        self.n_points = n_points
        self._sats = pd.Index(list(sp3.sats))

    @property
    def satellites(self) -> list[str]:
        """Satellites in the file."""
        return list(self._sats)

    def sat_state(self, sats: np.ndarray, t: np.ndarray) -> SatState:
        """Position, velocity and clock at GPS seconds ``t`` (transmit time).

        Parameters
        ----------
        sats : array of str (N,)
            Satellite ids, e.g. ``'G05'``.
        t : array of float (N,)
            Continuous GPS seconds; queries outside the file's span are invalid.
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        sats = np.broadcast_to(np.atleast_1d(np.asarray(sats, dtype=object)), t.shape)
        if len(t) == 0 or self.n_points < 2:
            return invalid_state(len(t))
        sat_idx = self._sats.get_indexer(np.asarray(sats, dtype=object))
        epochs = self.sp3.t
        inside = (sat_idx >= 0) & (t >= epochs[0]) & (t <= epochs[-1])
        s = np.where(inside, sat_idx, 0)
        pos, vel, pos_ok = self._positions(s, np.where(inside, t, epochs[0]))
        clock, clock_ok = self._clocks(s, np.where(inside, t, epochs[0]))
        valid = inside & pos_ok & clock_ok
        pos = np.where(valid[:, None], pos, np.nan)
        vel = np.where(valid[:, None], vel, np.nan)
        clock = np.where(valid, clock, np.nan)
        relativity = relativity_from_state(pos, vel)
        return SatState(pos, vel, clock, relativity, np.where(valid, 0.0, np.nan), valid)

    def _positions(self, s: np.ndarray, t: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        epochs = self.sp3.t
        n = self.n_points
        right = np.searchsorted(epochs, t, side="right")
        start = np.clip(right - n // 2, 0, len(epochs) - n)
        nodes = start[:, None] + np.arange(n)                        # (N, n)
        xyz = self.sp3.pos[nodes, s[:, None]]                        # (N, n, 3)
        ok = np.isfinite(xyz).all(axis=(1, 2))
        angle = OMEGA_E * (t[:, None] - epochs[nodes])               # rotate into axes of t
        c, sn = np.cos(angle), np.sin(angle)
        rotated = np.stack((c * xyz[..., 0] + sn * xyz[..., 1],
                            -sn * xyz[..., 0] + c * xyz[..., 1], xyz[..., 2]), axis=-1)
        scale = max(self.sp3.interval, 1.0)
        x = (epochs[nodes] - t[:, None]) / scale                     # query at x = 0
        value, slope = neville(x, np.nan_to_num(rotated))
        vel_inertial = slope / scale
        vel = vel_inertial - np.cross(np.array([0.0, 0.0, OMEGA_E]), value)
        return value, vel, ok

    def _clocks(self, s: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        epochs = self.sp3.t
        hi = np.clip(np.searchsorted(epochs, t, side="right"), 1, len(epochs) - 1)
        lo = hi - 1
        c_lo, c_hi = self.sp3.clock[lo, s], self.sp3.clock[hi, s]
        w = (t - epochs[lo]) / (epochs[hi] - epochs[lo])
        at_lo, at_hi = w <= 0.0, w >= 1.0
        clock = np.where(at_lo, c_lo, np.where(at_hi, c_hi, c_lo + w * (c_hi - c_lo)))
        ok = np.where(at_lo, np.isfinite(c_lo), np.where(at_hi, np.isfinite(c_hi),
                                                         np.isfinite(c_lo) & np.isfinite(c_hi)))
        return clock, ok


def neville(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Value and derivative at 0 of the polynomial through ``(x, y)``, by Neville's algorithm.

    Parameters
    ----------
    x : ndarray (N, n)
        Abscissae of the ``n`` nodes of each of ``N`` problems (distinct within a row).
    y : ndarray (N, n, k)
        Ordinates, ``k`` components.

    Returns
    -------
    value, derivative : ndarray (N, k)
    """
    p = y.copy()
    dp = np.zeros_like(y)
    n = x.shape[1]
    for level in range(1, n):
        xi = x[:, :n - level, None]
        xj = x[:, level:, None]
        denom = xi - xj
        left, right = p[:, :n - level], p[:, 1:n - level + 1]
        dleft, dright = dp[:, :n - level], dp[:, 1:n - level + 1]
        # P_{i..j}(0) = ((0 - x_j) P_{i..j-1} + (x_i - 0) P_{i+1..j}) / (x_i - x_j)
        p_new = (-xj * left + xi * right) / denom
        dp = (left - right - xj * dleft + xi * dright) / denom
        p = p_new
    return p[:, 0], dp[:, 0]
