"""The embedded demo scenario: a synthetic GPS constellation and a 4-minute drive, no input file.

Constellation (IS-GPS-200 nominal: 6 orbital planes, 55 deg inclination, semi-major axis
26,560 km, i.e. ``sqrt(A) = 5153.6 m^0.5``): 27 satellites, PRN 1-27, planes A-F with ascending
nodes 60 deg apart and 4 or 5 satellites per plane, evenly spaced in argument of latitude with a
15-deg phase step between planes; eccentricity U(0.002, 0.012), argument of perigee U(0, 360) deg,
``OMEGADOT = -8.0e-9 rad/s``, no harmonic corrections; clock bias N(0, (0.1 ms)^2), drift
N(0, (5e-12)^2), ``TGD`` N(0, (3 ns)^2); one record per satellite with toc = toe at the even two
hours before the drive, fit interval 4 h. The Klobuchar coefficients are those of the WVU
``brdc.18n`` header. Written with :func:`bcead.io.nav_writer.write_rinex2_nav` and read back
through :func:`bcead.io.nav.read_nav`, so the demo runs through exactly the workflow of a real
drive (the broadcast ephemeris is the satellites' truth here: no orbit or clock error).

Trajectory: 240 s at 10 Hz starting GPS week 2032, 500000 s (2018-12-21 18:53 GPS), at the WVU
nominal point: 40 s parked 3 m from it, a smooth start to 8 m/s, laps of a 200 m x 120 m
rounded rectangle (corner radius 20 m) starting at the parking spot, and 40 s parked
where the drive ends; three single epochs and one 1.5-s stretch are missing, like the reference
trajectories' gaps.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
import pymap3d

from bcead.constants import OMEGA_E, SECONDS_PER_WEEK
from bcead.replay.processes import stream
from bcead.replay.scenario import NOMINAL, Trajectory

WEEK = 2032
START_TOW = 500000.0
DURATION_S = 240.0
KLOBUCHAR_ALPHA = (0.8382e-08, -0.1490e-07, -0.5960e-07, 0.1192e-06)
KLOBUCHAR_BETA = (0.9421e05, -0.1311e06, -0.1311e06, 0.8520e06)
"""Ionosphere coefficients of the WVU ``brdc.18n`` header (2018-12-21)."""
PLANE_SIZES = (5, 4, 5, 4, 5, 4)


@dataclass
class Demo:
    """The demo's inputs: navigation records (for the writer) and the true trajectory."""

    nav_records: pd.DataFrame
    trajectory: Trajectory
    ion_alpha: tuple[float, ...] = KLOBUCHAR_ALPHA
    ion_beta: tuple[float, ...] = KLOBUCHAR_BETA


def constellation(seed: int, toe_tow: float, week: int = WEEK) -> pd.DataFrame:
    """Broadcast records of the synthetic constellation (see module doc)."""
    rng = stream(seed, "demo-constellation")
    rows = []
    prn = 0
    for plane, size in enumerate(PLANE_SIZES):
        for slot in range(size):
            prn += 1
            arg_lat = np.radians(360.0 * slot / size + 15.0 * plane)
            omega = rng.uniform(0.0, 2.0 * np.pi)
            rows.append({
                "prn": prn, "toc": week * SECONDS_PER_WEEK + toe_tow,
                "SVclockBias": rng.normal(0.0, 1e-4), "SVclockDrift": rng.normal(0.0, 5e-12),
                "SVclockDriftRate": 0.0, "IODE": float(prn), "Crs": 0.0, "DeltaN": 0.0,
                "M0": _wrap(arg_lat - omega), "Cuc": 0.0,
                "Eccentricity": rng.uniform(0.002, 0.012), "Cus": 0.0,
                "sqrtA": np.sqrt(26_560e3), "Toe": toe_tow, "Cic": 0.0,
                "Omega0": _wrap(np.radians(60.0 * plane) + OMEGA_E * toe_tow), "Cis": 0.0,
                "Io": np.radians(55.0), "Crc": 0.0, "omega": _wrap(omega),
                "OmegaDot": -8.0e-9, "IDOT": 0.0, "CodesL2": 1.0, "GPSWeek": float(week),
                "L2Pflag": 0.0, "SVacc": 2.0, "health": 0.0, "TGD": rng.normal(0.0, 3e-9),
                "IODC": float(prn), "TransTime": toe_tow - 30.0, "FitIntvl": 4.0})
    return pd.DataFrame(rows)


def _wrap(angle: float) -> float:
    return float((angle + np.pi) % (2.0 * np.pi) - np.pi)


def _lap_point(s: np.ndarray, width: float = 200.0, height: float = 120.0,
               radius: float = 20.0) -> tuple[np.ndarray, np.ndarray]:
    """East/north (m) along a rounded rectangle traversed clockwise from its south-west corner."""
    a, b = width - 2 * radius, height - 2 * radius
    quarter = np.pi * radius / 2.0
    pieces = [b, quarter, a, quarter, b, quarter, a, quarter]
    total = sum(pieces)
    s = np.mod(s, total)
    edges = np.cumsum([0.0, *pieces])
    k = np.clip(np.searchsorted(edges, s, side="right") - 1, 0, 7)
    u = s - edges[k]
    # start: west side going north (x = 0), corners turn right (clockwise)
    centres = [(radius, b), (a + radius, b), (a + radius, 0.0), (radius, 0.0)]
    e = np.empty_like(s)
    n = np.empty_like(s)
    straight = [(0.0, 0.0, 0.0, 1.0), (radius, b + radius, 1.0, 0.0),
                (a + 2 * radius, b, 0.0, -1.0), (a + radius, -radius, -1.0, 0.0)]
    for side in range(4):
        m = k == 2 * side
        x0, y0, dx, dy = straight[side]
        e[m], n[m] = x0 + dx * u[m], y0 + dy * u[m]
        m = k == 2 * side + 1
        cx, cy = centres[side]
        start = np.pi - side * np.pi / 2.0
        ang = start - u[m] / radius
        e[m], n[m] = cx + radius * np.cos(ang), cy + radius * np.sin(ang)
    return e, n


def trajectory(seed: int, week: int = WEEK, start_tow: float = START_TOW,
               duration_s: float = DURATION_S) -> Trajectory:
    """The demo's true trajectory (see module doc)."""
    t = np.round(np.arange(0.0, duration_s, 0.1), 1)
    v_max, ramp = 8.0, 5.0
    t_go, t_stop = 40.0, duration_s - 40.0
    speed = v_max * np.clip(np.minimum(t - t_go, t_stop - t) / ramp, 0.0, 1.0)
    s = np.r_[0.0, np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(t))]
    east, north = _lap_point(s)
    east = east - 3.0
    up = 0.02 * east
    lat0, lon0, h0 = pymap3d.ecef2geodetic(*NOMINAL, deg=True)
    x, y, z = pymap3d.enu2ecef(east, north, up, lat0, lon0, h0, deg=True)
    pos = np.column_stack((x, y, z))
    rng = stream(seed, "demo-gaps")
    drop = np.zeros(len(t), bool)
    drop[rng.choice(np.arange(50, len(t) - 50), 3, replace=False)] = True
    gap_start = int(rng.integers(1000, 1500))
    drop[gap_start:gap_start + 15] = True
    return Trajectory(week, start_tow + t[~drop], pos[~drop])


def make_demo(seed: int = 0) -> Demo:
    """The demo's navigation records and trajectory (deterministic in ``seed``)."""
    toe = np.floor(START_TOW / 7200.0) * 7200.0
    return Demo(constellation(seed, toe), trajectory(seed))
