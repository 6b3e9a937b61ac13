"""Which satellites the true antenna sees, and their true geometry.

The satellites' TRUE states come from the precise (SP3) orbit and clock where the file has them,
and from the broadcast ephemeris for satellites the SP3 lacks (G16 and G18 on 2018-12-21). The
receiver's own processing then uses the broadcast ephemeris, so it meets realistic broadcast
orbit and clock errors (about 1 m). The JPL rapid clocks are referenced to a time scale offset
from GPS time by a common -214 ns; the offset (the median SP3-minus-broadcast clock at the
scenario's middle epoch) is removed so that both sources share GPS time.

Candidates are found on a coarse 30-s grid (an elevation changes by less than 0.25 deg in 30 s,
and the route moves it by less than 0.02 deg), keeping those above the mask minus 1 deg at
either end of the interval and valid in both ephemerides; the exact geometry (light time,
Sagnac rotation, via :func:`bcead.model.geometry.transmit_geometry`) is then computed for every
candidate row and the 10-deg mask applied exactly (geodetic elevation from the true antenna).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bcead.constants import C_LIGHT
from bcead.model.geometry import Geometry, elevation_azimuth, transmit_geometry
from bcead.model.state import SatState

COARSE_STEP_S = 30.0


class TruthEphemeris:
    """Precise states where available, broadcast ones elsewhere, on GPS time (see module doc).

    Parameters
    ----------
    broadcast : Ephemeris
        Broadcast ephemeris (fallback, and the time reference of the clocks).
    precise : Ephemeris or None
        Precise ephemeris; when None the broadcast one is the truth.
    t_ref : float
        Continuous GPS seconds at which the clock reference offset is measured.
    """

    def __init__(self, broadcast, precise=None, t_ref: float | None = None):
        self.broadcast = broadcast
        self.precise = precise
        self.source = precise.source if precise is not None else broadcast.source
        self.clock_offset_s = 0.0
        if precise is not None and t_ref is not None:
            sats = np.array(sorted(set(precise.satellites) & set(broadcast.satellites)), object)
            t = np.full(len(sats), float(t_ref))
            a, b = precise.sat_state(sats, t), broadcast.sat_state(sats, t)
            ok = a.valid & b.valid
            if ok.any():
                self.clock_offset_s = float(np.median(a.clock[ok] - b.clock[ok]))

    @property
    def satellites(self) -> list[str]:
        names = set(self.broadcast.satellites)
        if self.precise is not None:
            names |= set(self.precise.satellites)
        return sorted(names)

    def sat_state(self, sats: np.ndarray, t: np.ndarray) -> SatState:
        """States at continuous GPS seconds ``t`` (transmit time)."""
        b = self.broadcast.sat_state(sats, t)
        if self.precise is None:
            return b
        p = self.precise.sat_state(sats, t)
        use = p.valid
        pick = lambda x, y: np.where(use.reshape(-1, *([1] * (x.ndim - 1))), x, y)  # noqa: E731
        return SatState(pick(p.pos, b.pos), pick(p.vel, b.vel),
                        pick(p.clock - self.clock_offset_s, b.clock),
                        pick(p.relativity, b.relativity), np.nan_to_num(b.tgd), p.valid | b.valid)


@dataclass
class SkyRows:
    """Rows (epoch x satellite) above the mask, with their true geometry."""

    epoch: np.ndarray
    """Index into the trajectory's epochs."""
    sat: np.ndarray
    prn: np.ndarray
    geometry: Geometry
    elevation: np.ndarray
    azimuth: np.ndarray


def candidates(truth, receiver, t: np.ndarray, pos: np.ndarray, mask_deg: float
               ) -> tuple[np.ndarray, np.ndarray]:
    """(epoch index, satellite id) pairs possibly above the mask, from a coarse grid."""
    sats = np.array(sorted(set(truth.satellites) & set(receiver.satellites)), dtype=object)
    coarse_t = np.arange(t[0], t[-1] + COARSE_STEP_S, COARSE_STEP_S)
    near = np.clip(np.searchsorted(t, coarse_t), 0, len(t) - 1)
    n_c, n_s = len(coarse_t), len(sats)
    tt = np.repeat(coarse_t, n_s)
    ss = np.tile(sats, n_c)
    rx = np.repeat(pos[near], n_s, axis=0)
    state = truth.sat_state(ss, tt - 0.075)
    ok = state.valid & receiver.sat_state(ss, tt - 0.075).valid
    el, _ = elevation_azimuth(rx, np.nan_to_num(state.pos, nan=1.0))
    up = (ok & (el > mask_deg - 1.0)).reshape(n_c, n_s)
    up_either = up[:-1] | up[1:] if n_c > 1 else up
    interval = np.clip(np.searchsorted(coarse_t, t, side="right") - 1, 0, len(up_either) - 1)
    epoch_idx, sat_idx = np.nonzero(up_either[interval])
    return epoch_idx, sats[sat_idx]


def visible_rows(truth, receiver, t: np.ndarray, pos: np.ndarray, clock_s: np.ndarray,
                 mask_deg: float = 10.0) -> SkyRows:
    """Satellites above the mask seen from the true antenna, sorted by (satellite, epoch).

    Parameters
    ----------
    truth, receiver : Ephemeris
        True satellite states; the receiver's (broadcast) ephemeris, to require validity.
    t : numpy.ndarray
        ``(n,)`` epoch time stamps, continuous GPS seconds (receiver time).
    pos : numpy.ndarray
        ``(n, 3)`` true antenna positions, ECEF m.
    clock_s : numpy.ndarray
        ``(n,)`` receiver clock bias, s: the true receive time is ``t - clock_s``.
    mask_deg : float
        Elevation mask, deg.
    """
    epoch, sat = candidates(truth, receiver, t, pos, mask_deg)
    order = np.lexsort((epoch, sat))
    epoch, sat = epoch[order], sat[order]
    geo = transmit_geometry(truth, sat, t[epoch] - clock_s[epoch], pos[epoch])
    el, az = elevation_azimuth(pos[epoch], np.nan_to_num(geo.sat_pos, nan=1.0))
    keep = geo.valid & (el >= mask_deg)
    sub = Geometry(*(getattr(geo, f)[keep] if getattr(geo, f) is not None else None
                     for f in ("sat_pos", "sat_vel", "sat_clock_m", "relativity_m", "tgd_m",
                               "range_m", "t_tx", "valid", "accuracy_m")))
    prn = np.array([int(s[1:]) for s in sat[keep]], dtype=np.int16)
    return SkyRows(epoch[keep], sat[keep], prn, sub, el[keep], az[keep])


def range_rate(geo: Geometry, rx_vel: np.ndarray, rx_pos: np.ndarray) -> np.ndarray:
    """Geometric range rate, m/s, from the satellite and receiver velocities (ECEF).

    ``u . (v_sat - v_rx)`` with both velocities in the ECEF axes of the receive time; the change
    of the flight time itself (a relative 3e-6) is neglected (about 0.01 m/s).
    """
    los = geo.sat_pos - rx_pos
    unit = los / np.linalg.norm(los, axis=1, keepdims=True)
    return np.einsum("ij,ij->i", unit, geo.sat_vel - rx_vel)


def clock_rate_m(truth, sats: np.ndarray, t_tx: np.ndarray, step: float = 0.5) -> np.ndarray:
    """Rate of the satellite clock (with relativity) as a range rate, m/s (central difference)."""
    a = truth.sat_state(sats, t_tx + step)
    b = truth.sat_state(sats, t_tx - step)
    return C_LIGHT * ((a.clock + a.relativity) - (b.clock + b.relativity)) / (2.0 * step)
