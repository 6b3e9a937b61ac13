"""Signal geometry: transmit time, Earth rotation during the flight, elevation and azimuth.

Transmit time, two ways:

- from the pseudorange (as GPSTk's BasicModel and RTKLIB do): ``t_tx = t_rx - P/c - dt_sat``.
  ``t_rx`` is the receiver's time stamp; the receiver clock error cancels because it is in both
  ``t_rx`` and ``P``. Exact for any receiver clock offset.
- from a known receiver position (``pseudorange=None``, used by the simulator): light-time
  iteration ``t_tx = t_rx - |sat(t_tx) - rx| / c`` with ``t_rx`` the true receive time.

The satellite position at ``t_tx`` is then rotated about the z axis by ``w_e * tau``, with
``tau`` the geometric flight time, into the ECEF frame of the receive time (Sagnac).

Precision: continuous GPS seconds near 2019 (1.2e9 s) resolve 2.4e-7 s in float64, so
``t_rx - t_tx`` is only good to about 70 m of light; the flight time used for the rotation is
therefore ``range / c``, and the time quantisation moves a satellite by less than 1 mm.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pymap3d

from bcead.constants import C_LIGHT, OMEGA_E
from bcead.model.atmosphere import klobuchar, tropo_slant
from bcead.model.state import Ephemeris, SatState

__all__ = ["Geometry", "PhysicalTerms", "Terms", "elevation_azimuth", "geodetic",
           "sagnac_rotate", "shapiro_delay", "transmit_geometry", "transmit_state"]

GM_EARTH = 3.986004418e14
"""IERS gravitational constant of the Earth, m^3/s^2."""
_NOMINAL_FLIGHT = 0.075


@dataclass(frozen=True)
class Geometry:
    """Satellite geometry for each (satellite, receive time) pair.

    Attributes
    ----------
    sat_pos : ndarray (N, 3)
        Satellite ECEF position at transmit time, in the receive-time frame, m.
    sat_vel : ndarray (N, 3)
        Satellite ECEF velocity at transmit time, rotated likewise, m/s.
    sat_clock_m : ndarray (N,)
        ``c`` x satellite clock offset without relativity, m.
    relativity_m : ndarray (N,)
        Relativistic term as a range, ``+2 r.v / c``, m (the table's ``relativity``).
    tgd_m : ndarray (N,)
        ``c`` x TGD, m.
    range_m : ndarray (N,)
        Geometric range from ``rx_pos`` to ``sat_pos``, m.
    t_tx : ndarray (N,)
        Transmit time, continuous GPS seconds.
    valid : ndarray (N,) of bool
        An ephemeris covered the transmit time.
    accuracy_m : ndarray (N,) or None
        Ephemeris 1-sigma accuracy where known (broadcast URA), m.
    """

    sat_pos: np.ndarray
    sat_vel: np.ndarray
    sat_clock_m: np.ndarray
    relativity_m: np.ndarray
    tgd_m: np.ndarray
    range_m: np.ndarray
    t_tx: np.ndarray
    valid: np.ndarray
    accuracy_m: np.ndarray | None = None


def transmit_state(eph: Ephemeris, sats: np.ndarray, t_rx: np.ndarray,
                   pseudorange: np.ndarray) -> tuple[SatState, np.ndarray]:
    """Satellite state at the transmit time implied by the pseudorange (no Sagnac rotation).

    Parameters
    ----------
    eph : Ephemeris
    sats : array of str (N,)
    t_rx : array (N,)
        Receiver time stamps, continuous GPS seconds.
    pseudorange : array (N,)
        Code pseudoranges, m.

    Returns
    -------
    state, t_tx : SatState, ndarray (N,)
    """
    t_rx = np.asarray(t_rx, dtype=float)
    t_signal = t_rx - np.asarray(pseudorange, dtype=float) / C_LIGHT
    first = eph.sat_state(sats, t_signal)
    offset = np.nan_to_num(first.clock + first.relativity)
    t_tx = t_signal - offset
    return eph.sat_state(sats, t_tx), t_tx


def sagnac_rotate(vectors: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Express ECEF vectors of time ``t - tau`` in the ECEF axes of time ``t``.

    Parameters
    ----------
    vectors : ndarray (N, 3)
    tau : ndarray (N,)
        Elapsed time, s.
    """
    angle = OMEGA_E * np.asarray(tau, dtype=float)
    c, s = np.cos(angle), np.sin(angle)
    x, y = vectors[:, 0], vectors[:, 1]
    return np.column_stack((c * x + s * y, -s * x + c * y, vectors[:, 2]))


def _rotated_range(pos: np.ndarray, rx: np.ndarray, iterations: int = 2
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Sagnac-rotated position and geometric range (flight time iterated)."""
    rng = np.linalg.norm(pos - rx, axis=1)
    for _ in range(iterations):
        rotated = sagnac_rotate(pos, rng / C_LIGHT)
        rng = np.linalg.norm(rotated - rx, axis=1)
    return rotated, rng


def transmit_geometry(eph: Ephemeris, sats: np.ndarray, t_rx: np.ndarray, rx_pos: np.ndarray,
                      pseudorange: np.ndarray | None = None) -> Geometry:
    """Satellite position and clock at transmit time, rotated into the receive-time frame.

    Parameters
    ----------
    eph : Ephemeris
        Broadcast or precise ephemeris.
    sats : array of str (N,)
        Satellite ids.
    t_rx : array (N,)
        Receive time, continuous GPS seconds (the receiver's stamp when ``pseudorange`` is
        given, the true time otherwise).
    rx_pos : array (N, 3) or (3,)
        Receiver ECEF position, m.
    pseudorange : array (N,), optional
        Code pseudoranges, m; when None the light time is iterated from ``rx_pos``.
    """
    t_rx = np.atleast_1d(np.asarray(t_rx, dtype=float))
    sats = np.broadcast_to(np.atleast_1d(np.asarray(sats, dtype=object)), t_rx.shape)
    rx = np.broadcast_to(np.asarray(rx_pos, dtype=float), (len(t_rx), 3))
    if pseudorange is not None:
        state, t_tx = transmit_state(eph, sats, t_rx, pseudorange)
    else:
        t_tx = t_rx - _NOMINAL_FLIGHT
        for _ in range(3):
            state = eph.sat_state(sats, t_tx)
            _, rng = _rotated_range(state.pos, rx, iterations=1)
            t_tx = t_rx - np.where(np.isfinite(rng), rng, _NOMINAL_FLIGHT * C_LIGHT) / C_LIGHT
        state = eph.sat_state(sats, t_tx)
    sat_pos, rng = _rotated_range(state.pos, rx)
    sat_vel = sagnac_rotate(state.vel, rng / C_LIGHT)
    accuracy = None if state.accuracy is None else state.accuracy
    return Geometry(sat_pos, sat_vel, C_LIGHT * state.clock, -C_LIGHT * state.relativity,
                    C_LIGHT * state.tgd, rng, t_tx, state.valid.copy(), accuracy)


def geodetic(rx_pos: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """WGS-84 latitude (deg), longitude (deg) and ellipsoidal height (m) of ECEF points."""
    rx = np.atleast_2d(np.asarray(rx_pos, dtype=float))
    lat, lon, h = pymap3d.ecef2geodetic(rx[:, 0], rx[:, 1], rx[:, 2], deg=True)
    return np.asarray(lat), np.asarray(lon), np.asarray(h)


def elevation_azimuth(rx_pos: np.ndarray, sat_pos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Geodetic elevation and azimuth (from north, clockwise) of satellites, degrees.

    Parameters
    ----------
    rx_pos : array (N, 3) or (3,)
        Receiver ECEF position, m.
    sat_pos : array (N, 3)
        Satellite ECEF position in the same frame, m.
    """
    sat = np.atleast_2d(np.asarray(sat_pos, dtype=float))
    rx = np.broadcast_to(np.asarray(rx_pos, dtype=float), sat.shape)
    lat, lon, h = geodetic(rx)
    az, el, _ = pymap3d.ecef2aer(sat[:, 0], sat[:, 1], sat[:, 2], lat, lon, h, deg=True)
    return np.asarray(el, dtype=float), np.asarray(az, dtype=float) % 360.0


def shapiro_delay(rx_pos: np.ndarray, sat_pos: np.ndarray) -> np.ndarray:
    """Gravitational (Shapiro) signal delay, m: ``2 GM / c^2 ln((rs + rr + d) / (rs + rr - d))``."""
    sat = np.atleast_2d(np.asarray(sat_pos, dtype=float))
    rx = np.broadcast_to(np.asarray(rx_pos, dtype=float), sat.shape)
    rs = np.linalg.norm(sat, axis=1)
    rr = np.linalg.norm(rx, axis=1)
    d = np.linalg.norm(sat - rx, axis=1)
    return 2.0 * GM_EARTH / C_LIGHT**2 * np.log((rs + rr + d) / (rs + rr - d))


@dataclass(frozen=True)
class Terms:
    """Model terms at receiver positions, one per row (what single point positioning needs).

    Attributes
    ----------
    sat_pos : ndarray (n, 3)
        Satellite position in the receive-time frame, m.
    elevation : ndarray (n,)
        deg.
    delay : ndarray (n,)
        Modelled delays still to subtract from the code, m.
    variance : ndarray (n,)
        Variance of those models, m^2.
    """

    sat_pos: np.ndarray
    elevation: np.ndarray
    delay: np.ndarray
    variance: np.ndarray


class PhysicalTerms:
    """Sagnac-rotated satellite, elevation/azimuth and delays at receiver positions.

    Parameters
    ----------
    pos_tx : array (n, 3)
        Satellite ECEF positions at transmit time (transmit-time frame), m.
    tow : array (n,)
        Receive time, GPS seconds of week (Klobuchar local time).
    doy : array (n,)
        Day of year (Niell mapping).
    alpha, beta : array (4,) or None
        Klobuchar coefficients; None disables the ionosphere.
    tropo_mapping : str
        ``"secant"``, ``"niell"`` or ``"none"``.
    iono_error_factor : float, default=0.5
        Klobuchar model error as a fraction of the delay (RTKLIB ERR_BRDCI).
    tropo_sigma_m : float, default=0.3
        Saastamoinen model error at zenith, m (RTKLIB ERR_SAAS).
    """

    def __init__(self, pos_tx, tow, doy, alpha, beta, tropo_mapping, *,
                 iono_error_factor: float = 0.5, tropo_sigma_m: float = 0.3):
        self.pos_tx, self.tow, self.doy = pos_tx, tow, doy
        self.alpha, self.beta = alpha, beta
        self.tropo_mapping = tropo_mapping
        self.iono_error_factor, self.tropo_sigma_m = iono_error_factor, tropo_sigma_m

    def at(self, rx_rows: np.ndarray, known: np.ndarray) -> dict[str, np.ndarray]:
        """All terms at ``rx_rows``; rows not ``known`` get el 90, az 0 and no delays."""
        rng = np.linalg.norm(self.pos_tx - rx_rows, axis=1)
        for _ in range(2):
            sat = sagnac_rotate(self.pos_tx, rng / C_LIGHT)
            rng = np.linalg.norm(sat - rx_rows, axis=1)
        n = len(rng)
        el, az = np.full(n, 90.0), np.zeros(n)
        iono, tropo, shapiro = np.zeros(n), np.zeros(n), np.zeros(n)
        if known.any():
            k = np.flatnonzero(known)
            el[k], az[k] = elevation_azimuth(rx_rows[k], sat[k])
            lat, lon, h = geodetic(rx_rows[k])
            if self.alpha is not None:
                iono[k] = klobuchar(self.alpha, self.beta, lat, lon, el[k], az[k], self.tow[k])
            if self.tropo_mapping != "none":
                tropo[k] = tropo_slant(lat, h, el[k], self.doy[k], mapping=self.tropo_mapping)
            shapiro[k] = shapiro_delay(rx_rows[k], sat[k])
        return {"sat": sat, "range": rng, "el": el, "az": az, "iono": iono, "tropo": tropo,
                "shapiro": shapiro}

    def __call__(self, rx_rows: np.ndarray, known: np.ndarray) -> Terms:
        t = self.at(rx_rows, known)
        sin_el = np.sin(np.radians(np.clip(t["el"], 1e-3, 90.0)))
        variance = (self.iono_error_factor * t["iono"]) ** 2
        if self.tropo_mapping != "none":
            variance = variance + (self.tropo_sigma_m / (sin_el + 0.1)) ** 2
        return Terms(t["sat"], t["el"], t["iono"] + t["tropo"] + t["shapiro"], variance)
