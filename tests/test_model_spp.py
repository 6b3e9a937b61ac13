"""Single point positioning: noise-free round trip, clocks, inter-system offset, screening."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pymap3d
import pytest

from bcead.constants import C_LIGHT, GPS_L1_WAVELENGTH
from bcead.model.atmosphere import klobuchar, tropo_slant
from bcead.model.build import ObservationSettings, build_table
from bcead.model.geometry import elevation_azimuth, geodetic, shapiro_delay, transmit_geometry
from bcead.model.spp import SppSettings, solve_spp

WEEK = 2032
STATION = np.array([856514.1467, -4843013.0689, 4047939.8237])  # the WVU nominal point


def synthesize(eph, nav, tow_true, rx, clock_s, *, mask=5.0):
    """Noise-free raw observations of a receiver at ``rx`` (all modelled delays applied)."""
    sats = np.asarray(eph.satellites, dtype=object)
    t_true = np.repeat(WEEK * 604800.0 + tow_true, len(sats))
    sat = np.tile(sats, len(tow_true))
    clock = np.repeat(clock_s, len(sats))
    rx_rows = np.repeat(np.atleast_2d(rx), len(sat), axis=0) if np.ndim(rx) == 1 else np.repeat(
        rx, len(sats), axis=0)
    geo = transmit_geometry(eph, sat, t_true, rx_rows)
    el, az = elevation_azimuth(rx_rows, geo.sat_pos)
    keep = geo.valid & (el > mask)
    lat, lon, h = geodetic(rx_rows)
    tow_stamp = tow_true.repeat(len(sats)) + clock
    iono = klobuchar(nav.ion_alpha, nav.ion_beta, lat, lon, el, az, tow_stamp)
    tropo = tropo_slant(lat, h, el, 355)
    pr = (geo.range_m + C_LIGHT * clock - geo.sat_clock_m + geo.relativity_m + geo.tgd_m + iono
          + tropo + shapiro_delay(rx_rows, geo.sat_pos))
    raw = pd.DataFrame({"week": WEEK, "tow": tow_stamp, "system": "G",
                        "prn": [int(s[1:]) for s in sat], "sat": sat, "pseudorange": pr,
                        "phase": pr - 2 * iono + 7.0e6 * GPS_L1_WAVELENGTH,
                        "doppler": np.nan, "snr": 45.0, "lli": 0, "epoch_flag": 0,
                        "wavelength": GPS_L1_WAVELENGTH})[keep].reset_index(drop=True)
    raw.attrs = {"source": "synthetic", "approx_position": None, "interval": None}
    return raw


def test_round_trip_static_station_within_1cm(eph, nav):
    tow = 498000.0 + np.arange(0.0, 600.0, 30.0)
    clock = 1e-4 + 2e-9 * (tow - tow[0])        # 30 km offset and a drift
    raw = synthesize(eph, nav, tow, STATION, clock)
    table = build_table(raw, eph, nav=nav)
    solution = solve_spp(table)
    assert len(solution) == len(tow)
    err = solution[["x", "y", "z"]].to_numpy() - STATION
    assert np.abs(err).max() < 0.01
    assert np.abs(solution["clock"].to_numpy() - C_LIGHT * clock).max() < 0.01
    # the a-priori position written into the table is that SPP solution
    assert np.abs(table[["rx_x", "rx_y", "rx_z"]].to_numpy() - STATION).max() < 0.01


def test_round_trip_from_header_and_nominal_apriori(eph, nav):
    tow = 499000.0 + np.arange(0.0, 120.0, 30.0)
    raw = synthesize(eph, nav, tow, STATION, np.full(len(tow), -3e-4))
    lat, lon, h = geodetic(STATION)
    far = np.array(pymap3d.enu2ecef(1500.0, -800.0, 0.0, lat[0], lon[0], h[0]))  # 1.7 km away
    table = build_table(raw, eph, nav=nav,
                        settings=ObservationSettings(apriori="nominal", nominal=tuple(far)))
    assert table.attrs["nominal"] == pytest.approx(list(far))
    solution = solve_spp(table)
    # corrections about a point 1.7 km away at the same height: Sagnac, elevation and pierce
    # points differ a little (the troposphere would not forgive a height difference)
    assert np.abs(solution[["x", "y", "z"]].to_numpy() - STATION).max() < 0.1


def test_moving_receiver(eph, nav):
    tow = 500000.0 + np.arange(0.0, 60.0, 1.0)
    east = np.array([0.98, 0.17, 0.0])
    rx = STATION + np.outer(15.0 * (tow - tow[0]), east)   # 15 m/s
    raw = synthesize(eph, nav, tow, rx, np.full(len(tow), 2e-4))
    solution = solve_spp(build_table(raw, eph, nav=nav))
    assert np.abs(solution[["x", "y", "z"]].to_numpy() - rx).max() < 0.01


def test_outlier_screening_removes_a_fault(eph, nav):
    tow = 498500.0 + np.arange(0.0, 90.0, 30.0)
    raw = synthesize(eph, nav, tow, STATION, np.zeros(len(tow)))
    rng = np.random.default_rng(3)
    raw["pseudorange"] += rng.normal(0.0, 0.5, len(raw))
    first = raw.index[raw["tow"] == tow[0]][0]
    raw.loc[first, "pseudorange"] += 80.0
    table = build_table(raw, eph, nav=nav)
    plain = solve_spp(table, SppSettings(chi2_alpha=None))
    screened = solve_spp(table, SppSettings(outlier_sigma=4.0))
    err_plain = np.linalg.norm(plain[["x", "y", "z"]].to_numpy()[0] - STATION)
    err_screened = np.linalg.norm(screened[["x", "y", "z"]].to_numpy()[0] - STATION)
    assert err_plain > 5.0 and err_screened < 3.0
    # without screening the chi-square test rejects the faulty epoch
    assert len(solve_spp(table)) == len(tow) - 1


def test_diagnostics_and_too_few_satellites(eph, nav):
    tow = 498000.0 + np.arange(0.0, 60.0, 30.0)
    table = build_table(synthesize(eph, nav, tow, STATION, np.zeros(2)), eph, nav=nav)
    out = solve_spp(table, diagnostics=True)
    assert {"epoch", "n_used", "gdop", "chi2"} <= set(out.columns)
    assert (out["n_used"] >= 4).all() and (out["gdop"] < 10).all()
    three = table[table.groupby("epoch").cumcount() < 3]
    assert len(solve_spp(three)) == 0
