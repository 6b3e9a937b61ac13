"""The GPS ionosphere-free combination of the L1 and L2 observables (``iono: iono_free``).

With ``f1 = 1575.42 MHz`` and ``f2 = 1227.60 MHz`` (IS-GPS-200), the first-order ionospheric
delay ``I / f^2`` cancels in::

    P_IF = a1 P1 - a2 P2,   L_IF = a1 L1 - a2 L2   (m),   a1 = f1^2 / (f1^2 - f2^2) = 2.5457,
                                                          a2 = f2^2 / (f1^2 - f2^2) = 1.5457

(IS-GPS-200 20.3.3.3.3.3 writes it ``(P2 - gamma P1) / (1 - gamma)``, ``gamma = (f1/f2)^2``; RTKLIB
``pntpos`` the same). Its satellite clock is the broadcast (or IGS precise) clock itself: both
refer to the P1 / P2 ionosphere-free combination, so the combination of P1 and P2 needs no group
delay term at all - not TGD (which only a single-frequency user applies: ``P1 - c TGD``,
IS-GPS-200 20.3.3.3.3.2) and not the P1-P2 DCB. Only codes other than P(Y) need their CODE
differential code bias to become P1 / P2, as in RTKLIB's ``prange``: ``P1 = C1 + c DCB(P1-C1)``
and ``P2 = C2 + c DCB(P2-C2)`` (L2C). In the table's sign convention (``pseudorange = ... +
code_bias``) the combination of the raw observables therefore carries
``code_bias = -a1 c DCB(P1-C1)`` where C/A code stood in for P1 and ``+a2 c DCB(P2-C2)`` where
L2C stood in for P2 (:func:`iono_free_code_bias`).

Per row the P(Y) code is taken where the file has it (RINEX 2 ``P1`` / ``P2``, RINEX 3 ``C1W``
/ ``C2W``...), else the civil code (``C1`` / ``C1C``, ``C2`` / ``C2L``); the phase combination
needs both phases, its arcs break at a loss of lock of either. With equal, independent noise
on both frequencies, the combination's noise is ``sqrt(a1^2 + a2^2) = 2.978`` times one
frequency's (:data:`NOISE_FACTOR`; RTKLIB rounds it to 3: ``varr *= SQR(3.0)``), for code and
phase alike; the table carries it (``attrs["code_noise_factor"]``, ``"phase_noise_factor"``)
and every a-priori noise model scales by it. The wind-up of the combined phase has the
narrow-lane wavelength ``c / (f1 + f2)`` = 10.7 cm (the table's ``wavelength``).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence

import numpy as np
import pandas as pd

from bcead.errors import InputError
from bcead.model.state import C_LIGHT

__all__ = ["A1", "A2", "NOISE_FACTOR", "WAVELENGTH", "combine", "iono_free_code_bias"]

log = logging.getLogger(__name__)

F1_HZ, F2_HZ = 1575.42e6, 1227.60e6
"""GPS L1 and L2 carriers, Hz (IS-GPS-200)."""
A1 = F1_HZ**2 / (F1_HZ**2 - F2_HZ**2)
"""Coefficient of the L1 observable, ``f1^2 / (f1^2 - f2^2)`` (2.5457)."""
A2 = F2_HZ**2 / (F1_HZ**2 - F2_HZ**2)
"""Coefficient of the L2 observable, ``f2^2 / (f1^2 - f2^2)`` (1.5457)."""
NOISE_FACTOR = math.hypot(A1, A2)
"""Standard deviation of the combination over that of one frequency, equal independent noise
on both (2.978)."""
WAVELENGTH = C_LIGHT / (F1_HZ + F2_HZ)
"""Wavelength of the combined phase's wind-up, m (the narrow lane, 0.107 m)."""

_NEEDED = ("pseudorange_p1", "pseudorange_2", "l2_civil", "phase_2", "lli_2")


def combine(raw: pd.DataFrame, source) -> tuple[pd.DataFrame, dict[str, int]]:
    """The raw frame with its code, phase, LLI and wavelength replaced by the combination.

    Parameters
    ----------
    raw : DataFrame
        :func:`bcead.io.rinex_obs.read_obs` frame read with ``second_frequency=True``.
    source
        The observation file, named in errors.

    Returns
    -------
    (DataFrame, dict)
        The rows (code NaN where a frequency's code is missing, phase NaN where a phase is),
        with boolean columns ``c1_used`` / ``c2_used`` (C/A code for P1, L2C for P2); and the
        counts ``p1``, ``c1``, ``p2``, ``c2`` of the codes used and ``one_frequency`` of the
        rows lacking one frequency's code.

    Raises
    ------
    InputError
        The file has no second-frequency code (one line naming what it has).
    """
    second = raw.attrs.get("second_signals") or {}
    if any(c not in raw.columns for c in _NEEDED) or not (second.get("P2") or second.get("C2")):
        types = " ".join(raw.attrs.get("gps_types") or []) or "none"
        raise InputError(source, "iono 'iono_free' needs two GPS frequencies (P1 or C1 with P2 "
                                 "or C2; RINEX 3 C1W / C1C with C2W / C2L), but the file's GPS "
                                 f"observation types are {types}: one frequency; use iono "
                                 "'klobuchar'")
    p1 = raw["pseudorange_p1"].to_numpy(float)
    c1 = raw["pseudorange"].to_numpy(float)
    code_2 = raw["pseudorange_2"].to_numpy(float)
    c1_used = ~np.isfinite(p1) & np.isfinite(c1)
    code_1 = np.where(c1_used, c1, p1)
    both = np.isfinite(code_1) & np.isfinite(code_2)
    c2_used = raw["l2_civil"].to_numpy(bool) & both
    phase = A1 * raw["phase"].to_numpy(float) - A2 * raw["phase_2"].to_numpy(float)
    out = raw.assign(
        pseudorange=np.where(both, A1 * code_1 - A2 * code_2, np.nan),
        phase=np.where(both, phase, np.nan),
        lli=np.maximum(raw["lli"].to_numpy(), raw["lli_2"].to_numpy()).astype(np.int8),
        wavelength=np.where(np.isfinite(phase), WAVELENGTH, np.nan),
        c1_used=c1_used & both, c2_used=c2_used)
    counts = {"p1": int((both & ~c1_used).sum()), "c1": int((both & c1_used).sum()),
              "p2": int((both & ~c2_used).sum()), "c2": int(c2_used.sum()),
              "one_frequency": int((np.isfinite(c1) & ~both).sum())}
    return out, counts


def iono_free_code_bias(sats: np.ndarray, c1_used: np.ndarray, c2_used: np.ndarray,
                        dcb: Sequence | None) -> np.ndarray:
    """Satellite code bias of the combination (the table's ``code_bias``), m.

    ``-a1 c DCB(P1-C1)`` where C/A code stood in for P1, ``+a2 c DCB(P2-C2)`` where L2C stood
    in for P2, 0 where P1 and P2 were used (see the module doc); without the DCB table a row
    needs, its term is 0 and one warning counts the rows.
    """
    tables = {getattr(table, "kind", None): table for table in (dcb or [])}
    sats = np.asarray(sats, dtype=object)
    bias = np.zeros(len(sats))
    for kind, used, sign in (("P1-C1", c1_used, -A1), ("P2-C2", c2_used, A2)):
        used = np.asarray(used, bool)
        if not used.any():
            continue
        table = tables.get(kind)
        if table is None:
            log.warning("iono_free: %d measurements use %s code without a %s DCB table "
                        "(the CODE %s file): its satellite biases, up to a few ns, stay in the "
                        "combined code (a few metres)", int(used.sum()), kind[-2:], kind,
                        kind.replace("-", ""))
            continue
        missing = sorted({s for s in sats[used] if s not in table})
        if missing:
            log.warning("%s DCB missing for %s; using 0", kind, ", ".join(missing))
        ns = np.array([table.get(s, 0.0) for s in sats[used]], dtype=float)
        bias[used] = sign * C_LIGHT * 1e-9 * ns
    return bias
