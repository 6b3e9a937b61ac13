"""Satellite states from ephemerides: the common interface and its constants.

Two implementations share one method, ``sat_state(sats, t) -> SatState``:

- :class:`~bcead.model.broadcast.BroadcastEphemeris` (IS-GPS-200 Keplerian broadcast orbits),
- :class:`~bcead.model.precise.PreciseEphemeris` (SP3 interpolation).

Both are importable from here: ``from bcead.model.ephemeris import BroadcastEphemeris``; the
state type, the interface and the constants live in :mod:`bcead.model.state`.

``t`` is the transmit time in continuous GPS seconds (``week * 604800 + tow``). Positions are in
the ECEF frame of ``t`` (no Sagnac rotation here, see :mod:`bcead.model.geometry`).

Sign of the clock terms: the satellite clock offset is ``clock + relativity`` (seconds, positive
when the satellite clock is ahead), so a pseudorange holds ``- c (clock + relativity)`` and, for an
L1 C/A user of broadcast clocks, ``+ c tgd``.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence

import numpy as np

from bcead.model.broadcast import BroadcastEphemeris
from bcead.model.precise import PreciseEphemeris
from bcead.model.state import (
    C_LIGHT,
    GM_GPS,
    OMEGA_E,
    Ephemeris,
    SatState,
    invalid_state,
    relativity_from_state,
)

__all__ = ["BETA_P1P2", "C_LIGHT", "GM_GPS", "OMEGA_E", "BroadcastEphemeris", "Ephemeris",
           "PreciseEphemeris", "SatState", "code_bias_m", "invalid_state",
           "relativity_from_state"]

log = logging.getLogger(__name__)

BETA_P1P2 = 1227.60**2 / (1575.42**2 - 1227.60**2)
"""f2^2 / (f1^2 - f2^2) for GPS L1/L2 (about 1.5457): P1 bias of the P1/P2 iono-free clocks."""


def code_bias_m(sats: np.ndarray, ephemeris: Ephemeris, tgd_s: np.ndarray,
                dcb: Sequence[dict] | None = None, *, code: str = "C") -> np.ndarray:
    """Satellite code bias of the L1 pseudorange, m (the table's ``code_bias``).

    Both broadcast and IGS clocks refer to the P1/P2 ionosphere-free combination, so
    ``P1 = ... - c beta DCB(P1-P2)`` and ``C1 = P1 - c DCB(P1-C1)``.

    - Broadcast clocks: ``c TGD`` (IS-GPS-200: TGD = -beta DCB(P1-P2) as broadcast), and
      for C/A code ``- c DCB(P1-C1)`` when a P1-C1 table is given.
    - Precise clocks: ``-c (beta DCB(P1-P2) + DCB(P1-C1))`` (the authors' CorrectCodeBiases,
      [BCE] examples/rnx_2_gtsam.cpp); the P1-C1 term only for C/A code. Without DCB
      tables the bias is 0 (logged).

    Parameters
    ----------
    sats : array of str (n,)
    ephemeris : Ephemeris
        Its ``clock_reference`` decides between the two rules.
    tgd_s : array (n,)
        Broadcast TGD, s.
    dcb : sequence of DcbTable, optional
        Tables with ``kind`` ``'P1-C1'`` / ``'P1-P2'``, ns per satellite.
    code : {"C", "P"}
        The pseudorange is C/A (``C1``) or P code (``P1``).
    """
    tables = {getattr(table, "kind", None): table for table in (dcb or [])}
    sats = np.asarray(sats, dtype=object)

    def lookup(kind: str) -> np.ndarray:
        table = tables.get(kind)
        if table is None:
            return np.zeros(len(sats))
        missing = sorted({s for s in sats if s not in table})
        if missing:
            log.warning("%s DCB missing for %s; using 0", kind, ", ".join(missing))
        return 1e-9 * C_LIGHT * np.array([table.get(s, 0.0) for s in sats], dtype=float)

    p1c1 = lookup("P1-C1") if code == "C" else np.zeros(len(sats))
    if getattr(ephemeris, "clock_reference", "broadcast") == "precise":
        if "P1-P2" not in tables:
            log.warning("precise clocks without a P1-P2 DCB table: code biases set to 0")
        return -(BETA_P1P2 * lookup("P1-P2") + p1c1)
    return C_LIGHT * np.nan_to_num(np.asarray(tgd_s, dtype=float)) - p1c1
