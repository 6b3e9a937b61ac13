"""Which L1-band signal of each system the reader takes, and its carrier wavelength.

RINEX 2 has one code per band (``C1 L1 D1 S1``). RINEX 3 names the tracking mode; per system the
first available of a short preference list is used: GPS, GLONASS, SBAS, QZSS ``1C`` (C/A);
Galileo ``1C`` then ``1X`` (E1); BeiDou ``2I`` (B1I; ``1I`` in RINEX 3.01/3.02). NavIC has no
L1-band signal here and is skipped.
"""

from __future__ import annotations

import logging
from os import PathLike

import numpy as np

from bcead.constants import C_LIGHT
from bcead.io.rinex_obs_header import ObsHeader

log = logging.getLogger(__name__)

L1_HZ = 1575.42e6
"""GPS L1, Galileo E1, SBAS L1, QZSS L1 carrier, Hz."""
B1I_HZ = 1561.098e6
"""BeiDou B1I carrier, Hz."""
GLONASS_G1_HZ, GLONASS_G1_STEP_HZ = 1602.0e6, 0.5625e6
"""GLONASS G1 FDMA: 1602 MHz + k x 562.5 kHz for frequency channel k (-7..+6)."""

_PREFERENCE = {"G": ("1C",), "R": ("1C",), "E": ("1C", "1X"), "S": ("1C",), "J": ("1C",),
               "C": ("2I", "1I")}


def choose_signals(header: ObsHeader, systems: list[str],
                   path: str | PathLike | None = None) -> dict[str, str]:
    """Signal per system: ``"1"`` in RINEX 2 (C1 L1 D1 S1), e.g. ``"1C"`` in RINEX 3."""
    chosen = {}
    for system in systems:
        types = header.types_for(system)
        if header.major == 2:
            candidates = ("1",) if system in "GRESJ" else ()
        else:
            candidates = _PREFERENCE.get(system, ())
        signal = next((c for c in candidates if f"C{c}" in types or f"L{c}" in types), None)
        if signal is None:
            log.info("%s: no L1-band observation types for system %s among %s; skipped",
                     path, system, types)
            continue
        chosen[system] = signal
    return chosen


def wavelengths(header: ObsHeader, system: np.ndarray, prn: np.ndarray) -> np.ndarray:
    """Carrier wavelength (m) per row; NaN where unknown (e.g. GLONASS without channel)."""
    system = np.asarray(system).astype(str)
    out = np.full(len(system), np.nan)
    out[np.isin(system, ["G", "E", "S", "J"])] = C_LIGHT / L1_HZ
    if header.major == 3:
        out[system == "C"] = C_LIGHT / B1I_HZ
    glonass = np.flatnonzero(system == "R")
    if glonass.size and header.glonass_channel:
        channel = np.array([header.glonass_channel.get(int(p), np.nan) for p in prn[glonass]])
        out[glonass] = C_LIGHT / (GLONASS_G1_HZ + channel * GLONASS_G1_STEP_HZ)
    return out


GPS_L2_HZ = 1227.60e6
"""GPS L2 carrier, Hz (IS-GPS-200)."""

_SECOND = {
    # field: (RINEX 2 types, RINEX 3 GPS types), in order of preference
    "P1": (("P1",), ("C1W", "C1P", "C1Y")),
    "P2": (("P2",), ("C2W", "C2P", "C2Y", "C2D")),
    "C2": (("C2",), ("C2L", "C2X", "C2S", "C2C")),
    "L2": (("L2",), ("L2W", "L2P", "L2Y", "L2D", "L2L", "L2X", "L2S", "L2C")),
}
"""The GPS types of the second-frequency fields: the L1 P(Y) code (RINEX 3 ``W`` is the
semi-codeless P(Y) tracking of most geodetic receivers), the L2 P(Y) code, the L2 civil code
(L2C) and the L2 phase (the P(Y) tracking's first)."""


def second_frequency_types(header: ObsHeader, system: str) -> dict[str, str | None]:
    """The RINEX types of the fields ``P1 P2 C2 L2`` of ``system`` (GPS only; None where the
    file has none): what the ionosphere-free combination needs besides C1 / L1."""
    types = header.types_for(system)
    if system != "G":
        return dict.fromkeys(_SECOND)
    version = 0 if header.major == 2 else 1
    return {field: next((t for t in options[version] if t in types), None)
            for field, options in _SECOND.items()}
