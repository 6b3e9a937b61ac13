"""GPS broadcast ephemerides (IS-GPS-200 user algorithm), vectorised over queries.

For each query ``(sat, t)`` the record with the closest time of ephemeris is used, among the
healthy records of that satellite whose fit interval covers ``t`` (half the broadcast fit interval,
at least 2 h either side of toe: 4-hour curve fits). The week of toe is taken from the time of
clock (toc and toe are never half a week apart), which handles week crossovers and files that
write 10-bit or otherwise inconsistent week numbers.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from bcead.constants import GM_GPS, OMEGA_E, SECONDS_PER_WEEK
from bcead.io.nav import BroadcastNav
from bcead.model.state import SatState, invalid_state

__all__ = ["BroadcastEphemeris"]

F_REL = -4.442807633e-10
"""IS-GPS-200 relativistic constant F = -2 sqrt(mu) / c^2, s/m^(1/2)."""
HALF_WEEK = 302_400.0
_FIELDS = ("SVclockBias", "SVclockDrift", "SVclockDriftRate", "Crs", "DeltaN", "M0", "Cuc",
           "Eccentricity", "Cus", "sqrtA", "Toe", "Cic", "Omega0", "Cis", "Io", "Crc", "omega",
           "OmegaDot", "IDOT", "health", "TGD", "SVacc", "FitIntvl", "IODE")
_GPS_EPOCH = np.datetime64("1980-01-06T00:00:00", "ns")


class BroadcastEphemeris:
    """Satellite states from a :class:`~bcead.io.nav.BroadcastNav`.

    Parameters
    ----------
    nav : BroadcastNav
        The navigation file's content.
    include_unhealthy : bool, default=False
        Use records whose health word is not 0.
    """

    clock_reference = "broadcast"

    def __init__(self, nav: BroadcastNav, *, include_unhealthy: bool = False):
        self.source = nav.source
        self.nav = nav
        self.include_unhealthy = include_unhealthy
        self._records = _flatten(nav)
        self._table_by_sat()

    @property
    def satellites(self) -> list[str]:
        """Satellites with at least one usable record."""
        return list(self._sats)

    def _table_by_sat(self) -> None:
        rec = self._records
        usable = np.ones(len(rec["sat"]), bool)
        if not self.include_unhealthy:
            usable &= np.nan_to_num(rec["health"], nan=0.0) == 0.0
        sats = np.unique(rec["sat"][usable])
        self._sats = pd.Index(sats)
        per_sat = [np.flatnonzero(usable & (rec["sat"] == s)) for s in sats]
        width = max((len(p) for p in per_sat), default=1)
        rows = max(len(sats), 1)  # one dummy row keeps the lookups valid when nothing is usable
        self._index = np.zeros((rows, width), np.int64)
        self._toe = np.full((rows, width), np.inf)
        for i, rows in enumerate(per_sat):
            self._index[i, :len(rows)] = rows
            self._toe[i, :len(rows)] = rec["toe_t"][rows]

    def select(self, sats: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Record index per query and whether one was found."""
        sat_idx = self._sats.get_indexer(np.asarray(sats, dtype=object))
        known = sat_idx >= 0
        toe = self._toe[np.where(known, sat_idx, 0)]
        index = self._index[np.where(known, sat_idx, 0)]
        age = np.abs(t[:, None] - toe)
        half_fit = self._records["half_fit"][index]
        age = np.where(age <= half_fit, age, np.inf)
        best = np.argmin(age, axis=1)
        rows = np.arange(len(t))
        found = known & np.isfinite(age[rows, best])
        return index[rows, best], found

    def sat_state(self, sats: np.ndarray, t: np.ndarray) -> SatState:
        """Position, velocity and clock at GPS seconds ``t`` (transmit time).

        Parameters
        ----------
        sats : array of str (N,)
            Satellite ids, e.g. ``'G05'``; other systems are returned invalid.
        t : array of float (N,)
            Continuous GPS seconds.
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        sats = np.broadcast_to(np.atleast_1d(np.asarray(sats, dtype=object)), t.shape)
        if len(t) == 0:
            return invalid_state(0)
        record, found = self.select(sats, t)
        rec = {k: v[record] for k, v in self._records.items() if k != "sat"}
        state = _kepler_state(rec, t)
        dt_clock = t - rec["toc_t"]
        clock = rec["SVclockBias"] + dt_clock * (rec["SVclockDrift"]
                                                 + dt_clock * rec["SVclockDriftRate"])
        relativity = F_REL * rec["Eccentricity"] * rec["sqrtA"] * np.sin(state["E"])
        tgd = np.nan_to_num(rec["TGD"], nan=0.0)
        pos = np.where(found[:, None], state["pos"], np.nan)
        vel = np.where(found[:, None], state["vel"], np.nan)
        nan_if = lambda x: np.where(found, x, np.nan)  # noqa: E731
        return SatState(pos, vel, nan_if(clock), nan_if(relativity), nan_if(tgd), found,
                        nan_if(rec["SVacc"]))


def _flatten(nav: BroadcastNav) -> dict[str, np.ndarray]:
    """One entry per record (time of clock x satellite with data)."""
    ds = nav.dataset
    sqrt_a = ds["sqrtA"].to_numpy()
    t_idx, s_idx = np.nonzero(np.isfinite(sqrt_a))
    rec: dict[str, np.ndarray] = {
        name: (ds[name].to_numpy()[t_idx, s_idx].astype(float) if name in ds
               else np.full(len(t_idx), np.nan)) for name in _FIELDS}
    rec["sat"] = ds["sv"].to_numpy().astype(str)[s_idx].astype(object)
    toc = (ds["time"].to_numpy().astype("datetime64[ns]") - _GPS_EPOCH) / np.timedelta64(1, "s")
    rec["toc_t"] = toc[t_idx].astype(float)
    week = np.floor(rec["toc_t"] / SECONDS_PER_WEEK)
    toe_t = week * SECONDS_PER_WEEK + rec["Toe"]
    toe_t = np.where(toe_t - rec["toc_t"] > HALF_WEEK, toe_t - SECONDS_PER_WEEK, toe_t)
    rec["toe_t"] = np.where(rec["toc_t"] - toe_t > HALF_WEEK, toe_t + SECONDS_PER_WEEK, toe_t)
    fit_hours = np.nan_to_num(rec["FitIntvl"], nan=0.0)
    rec["half_fit"] = np.maximum(fit_hours, 4.0) * 1800.0
    return rec


def _kepler_state(rec: dict[str, np.ndarray], t: np.ndarray) -> dict[str, np.ndarray]:
    """IS-GPS-200 Table 20-IV: ECEF position and velocity at ``t``."""
    a = rec["sqrtA"] ** 2
    e = rec["Eccentricity"]
    tk = t - rec["toe_t"]
    n = np.sqrt(GM_GPS / a**3) + rec["DeltaN"]
    mean_anomaly = rec["M0"] + n * tk
    ecc_anomaly = _solve_kepler(mean_anomaly, e)
    sin_e, cos_e = np.sin(ecc_anomaly), np.cos(ecc_anomaly)
    one_minus = 1.0 - e * cos_e
    nu = np.arctan2(np.sqrt(1.0 - e**2) * sin_e, cos_e - e)
    phi = nu + rec["omega"]
    s2, c2 = np.sin(2.0 * phi), np.cos(2.0 * phi)
    u = phi + rec["Cus"] * s2 + rec["Cuc"] * c2
    r = a * one_minus + rec["Crs"] * s2 + rec["Crc"] * c2
    inc = rec["Io"] + rec["Cis"] * s2 + rec["Cic"] * c2 + rec["IDOT"] * tk
    omega_rate = rec["OmegaDot"] - OMEGA_E
    node = rec["Omega0"] + omega_rate * tk - OMEGA_E * rec["Toe"]
    x_orb, y_orb = r * np.cos(u), r * np.sin(u)
    # time derivatives
    e_dot = n / one_minus
    nu_dot = e_dot * np.sqrt(1.0 - e**2) / one_minus
    u_dot = nu_dot * (1.0 + 2.0 * (rec["Cus"] * c2 - rec["Cuc"] * s2))
    r_dot = a * e * sin_e * e_dot + 2.0 * nu_dot * (rec["Crs"] * c2 - rec["Crc"] * s2)
    inc_dot = rec["IDOT"] + 2.0 * nu_dot * (rec["Cis"] * c2 - rec["Cic"] * s2)
    xo_dot = r_dot * np.cos(u) - y_orb * u_dot
    yo_dot = r_dot * np.sin(u) + x_orb * u_dot
    cn, sn, ci, si = np.cos(node), np.sin(node), np.cos(inc), np.sin(inc)
    pos = np.column_stack((x_orb * cn - y_orb * ci * sn, x_orb * sn + y_orb * ci * cn,
                           y_orb * si))
    vel = np.column_stack((
        xo_dot * cn - yo_dot * ci * sn + y_orb * si * sn * inc_dot - pos[:, 1] * omega_rate,
        xo_dot * sn + yo_dot * ci * cn - y_orb * si * cn * inc_dot + pos[:, 0] * omega_rate,
        yo_dot * si + y_orb * ci * inc_dot))
    return {"pos": pos, "vel": vel, "E": ecc_anomaly}


def _solve_kepler(mean_anomaly: np.ndarray, e: np.ndarray) -> np.ndarray:
    """Eccentric anomaly from Kepler's equation M = E - e sin E (Newton iterations)."""
    ecc = mean_anomaly.copy()
    for _ in range(20):
        step = (ecc - e * np.sin(ecc) - mean_anomaly) / (1.0 - e * np.cos(ecc))
        ecc -= step
        if not np.any(np.abs(step) > 1e-14):
            break
    return ecc
