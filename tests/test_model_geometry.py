"""Transmit time, Sagnac rotation, elevation/azimuth and the Shapiro delay."""

from __future__ import annotations

import numpy as np
import pymap3d
import pytest

from bcead.constants import C_LIGHT, OMEGA_E
from bcead.model.geometry import (
    elevation_azimuth,
    sagnac_rotate,
    shapiro_delay,
    transmit_geometry,
)

WEEK0 = 2032 * 604800.0
NOMINAL = np.array([856514.1467, -4843013.0689, 4047939.8237])


@pytest.fixture(scope="module")
def sats(eph):
    return np.asarray(eph.satellites, dtype=object)


def test_light_time_is_consistent(eph, sats):
    t_rx = np.full(len(sats), WEEK0 + 499000.0)
    geo = transmit_geometry(eph, sats, t_rx, NOMINAL)
    ok = geo.valid
    assert ok.sum() > 25
    flight = t_rx[ok] - geo.t_tx[ok]
    # continuous GPS seconds near 1.2e9 resolve 2.4e-7 s (72 m of light, < 1 mm of satellite)
    resolution = np.spacing(WEEK0)
    assert np.abs(geo.range_m[ok] - C_LIGHT * flight).max() < C_LIGHT * resolution
    assert np.abs(np.linalg.norm(geo.sat_pos[ok] - NOMINAL, axis=1) - geo.range_m[ok]).max() < 1e-6
    state = eph.sat_state(sats[ok], geo.t_tx[ok])
    assert np.allclose(sagnac_rotate(state.pos, geo.range_m[ok] / C_LIGHT), geo.sat_pos[ok],
                       atol=1e-6)


def test_pseudorange_and_position_give_the_same_transmit_time(eph, sats):
    """A pseudorange with any receiver clock offset leads back to the true transmit time."""
    t_true = np.full(len(sats), WEEK0 + 499000.0)
    truth = transmit_geometry(eph, sats, t_true, NOMINAL)
    ok = truth.valid
    clock_rx = 2.5e-4  # s
    pseudorange = (truth.range_m + C_LIGHT * clock_rx - truth.sat_clock_m + truth.relativity_m)
    stamped = transmit_geometry(eph, sats[ok], t_true[ok] + clock_rx, NOMINAL, pseudorange[ok])
    assert np.abs(stamped.t_tx - truth.t_tx[ok]).max() <= 2 * np.spacing(WEEK0)
    assert np.abs(stamped.sat_pos - truth.sat_pos[ok]).max() < 1e-3
    assert np.abs(stamped.range_m - truth.range_m[ok]).max() < 1e-3


def test_sagnac_rotation_is_about_z_by_omega_tau():
    r = np.array([[26_000e3, 0.0, 1e6]])
    rotated = sagnac_rotate(r, np.array([0.07]))
    assert rotated[0, 2] == r[0, 2]
    assert np.linalg.norm(rotated) == pytest.approx(np.linalg.norm(r))
    # a fixed inertial point appears to move westward (negative y) in later ECEF axes
    assert rotated[0, 1] == pytest.approx(-26_000e3 * OMEGA_E * 0.07, rel=1e-6)


def test_elevation_azimuth_of_cardinal_directions():
    lat, lon, h = 39.6453, -79.9706, 313.9
    targets = [(0.0, 90.0), (0.0, 20.0), (90.0, 30.0), (225.0, 45.0)]
    sat = np.array([pymap3d.aer2ecef(az, el, 2.0e7, lat, lon, h) for az, el in targets])
    rx = np.array(pymap3d.geodetic2ecef(lat, lon, h))
    el, az = elevation_azimuth(rx, sat)
    assert np.allclose(el, [t[1] for t in targets], atol=1e-7)
    assert np.allclose(az[1:], [t[0] for t in targets[1:]], atol=1e-7)


def test_shapiro_delay_is_one_to_two_centimetres(eph, sats):
    geo = transmit_geometry(eph, sats, np.full(len(sats), WEEK0 + 499000.0), NOMINAL)
    el, _ = elevation_azimuth(NOMINAL, geo.sat_pos[geo.valid])
    delay = shapiro_delay(NOMINAL, geo.sat_pos[geo.valid])
    up = el > 0
    assert np.all((delay[up] > 0.010) & (delay[up] < 0.020))
    assert np.corrcoef(el[up], delay[up])[0, 1] < -0.9  # longer path, larger delay
