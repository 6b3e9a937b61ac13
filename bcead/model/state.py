"""What every ephemeris shares: the satellite-state type, its interface and the constants.

:class:`SatState` is what ``sat_state(sats, t)`` of every :class:`Ephemeris` returns
(:class:`~bcead.model.broadcast.BroadcastEphemeris`, :class:`~bcead.model.precise.
PreciseEphemeris`); the implementations and :mod:`bcead.model.ephemeris` import it from here, so
no module of :mod:`bcead.model` imports another in a cycle.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from bcead.constants import C_LIGHT, GM_GPS, OMEGA_E  # re-exported (__all__)

__all__ = ["C_LIGHT", "GM_GPS", "OMEGA_E", "Ephemeris", "SatState", "invalid_state",
           "relativity_from_state"]



@dataclass(frozen=True)
class SatState:
    """Satellite states at (transmit) times, one row per query.

    Attributes
    ----------
    pos : ndarray (N, 3)
        ECEF position at ``t`` in the frame of ``t``, m (NaN where not valid).
    vel : ndarray (N, 3)
        ECEF velocity (rotating frame), m/s.
    clock : ndarray (N,)
        Clock offset without the relativistic term, s.
    relativity : ndarray (N,)
        Periodic relativistic clock term, s (IS-GPS-200 sign: added to ``clock``;
        equals ``-2 r.v / c^2``).
    tgd : ndarray (N,)
        L1 group delay differential, s (0 for precise ephemerides).
    valid : ndarray (N,) of bool
        False where no usable ephemeris covers the query.
    accuracy : ndarray (N,) or None
        1-sigma range accuracy of the ephemeris where known (broadcast URA), m.
    """

    pos: np.ndarray
    vel: np.ndarray
    clock: np.ndarray
    relativity: np.ndarray
    tgd: np.ndarray
    valid: np.ndarray
    accuracy: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.valid)


class Ephemeris(Protocol):
    """What :mod:`bcead.model.geometry` needs from an ephemeris."""

    source: str
    clock_reference: str  # "broadcast" or "precise"

    def sat_state(self, sats: np.ndarray, t: np.ndarray) -> SatState:
        """States of satellites ``sats`` (ids like ``'G05'``) at GPS seconds ``t``."""
        ...


def invalid_state(n: int) -> SatState:
    """A :class:`SatState` of ``n`` rows, all invalid (NaN)."""
    nan3 = np.full((n, 3), np.nan)
    nan1 = np.full(n, np.nan)
    return SatState(nan3, nan3.copy(), nan1, nan1.copy(), nan1.copy(), np.zeros(n, bool))


def relativity_from_state(pos: np.ndarray, vel: np.ndarray) -> np.ndarray:
    """Periodic relativistic clock term ``-2 r.v / c^2``, s, from ECEF position and velocity.

    ``r.v`` is the same in ECEF and inertial axes because ``(w x r) . r = 0``.
    """
    return -2.0 * np.einsum("ij,ij->i", pos, vel) / C_LIGHT**2
