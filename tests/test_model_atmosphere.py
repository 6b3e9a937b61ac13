"""Klobuchar and Saastamoinen: hand-computed values and the models' structure."""

from __future__ import annotations

import numpy as np
import pytest

from bcead.constants import C_LIGHT
from bcead.model.atmosphere import klobuchar, niell_mapping, saastamoinen_zenith, tropo_slant

ALPHA = np.array([0.8382e-8, -0.1490e-7, -0.5960e-7, 0.1192e-6])  # brdc.18n header
BETA = np.array([0.9421e5, -0.1311e6, -0.1311e6, 0.8520e6])


def test_klobuchar_night_is_the_constant_5ns_times_obliquity():
    # local time 02:00 at longitude 0 -> outside the cosine's half period
    delay = klobuchar(ALPHA, BETA, 0.0, 0.0, 90.0, 0.0, 2 * 3600.0)
    obliquity = 1.0 + 16.0 * (0.53 - 0.5) ** 3
    assert delay == pytest.approx(C_LIGHT * 5e-9 * obliquity, rel=1e-12)


def test_klobuchar_peak_at_14h_local_time_equals_amplitude():
    lat, lon = 20.0, 30.0  # zenith, azimuth 0: pierce point psi north of the receiver
    psi = 0.0137 / (0.5 + 0.11) - 0.022
    lat_i, lon_i = lat / 180.0 + psi, lon / 180.0
    tow = (14 * 3600.0 - 4.32e4 * lon_i) % 86400.0
    lat_m = lat_i + 0.064 * np.cos((lon_i - 1.617) * np.pi)
    amplitude = sum(a * lat_m**n for n, a in enumerate(ALPHA))
    obliquity = 1.0 + 16.0 * (0.53 - 0.5) ** 3
    expected = C_LIGHT * obliquity * (5e-9 + amplitude)
    assert klobuchar(ALPHA, BETA, lat, lon, 90.0, 0.0, tow) == pytest.approx(expected, rel=1e-9)


def test_klobuchar_grows_towards_the_horizon():
    el = np.array([90.0, 60.0, 30.0, 15.0, 5.0])
    delay = klobuchar(ALPHA, BETA, 39.6, -80.0, el, np.zeros(5), 499000.0)
    assert np.all(np.diff(delay) > 0)
    assert 2.5 < delay[-1] / delay[0] < 3.5


def test_saastamoinen_zenith_at_sea_level_by_hand():
    hydrostatic, wet = saastamoinen_zenith(45.0, 0.0)
    assert hydrostatic == pytest.approx(0.0022768 * 1013.25, rel=1e-9)     # cos(90 deg) = 0
    temp = 288.16
    vapour = 6.108 * 0.7 * np.exp((17.15 * temp - 4684.0) / (temp - 38.45))
    assert wet == pytest.approx(0.002277 * (1255.0 / temp + 0.05) * vapour, rel=1e-9)
    assert 0.10 < wet < 0.14


def test_secant_mapping_and_limits():
    zen = tropo_slant(39.6, 314.0, 90.0, 355)
    assert tropo_slant(39.6, 314.0, 30.0, 355) == pytest.approx(2 * zen)
    assert tropo_slant(39.6, 314.0, np.array([0.0, -5.0]), 355).tolist() == [0.0, 0.0]
    assert tropo_slant(39.6, 2e4, 45.0, 355) == 0.0
    higher = tropo_slant(39.6, 2000.0, 90.0, 355)
    assert higher < zen  # less air above


def test_niell_mapping_values_and_shape():
    m_h, m_w = niell_mapping(45.0, 0.0, np.array([90.0, 30.0, 5.0]), 180)
    assert m_h[0] == pytest.approx(1.0) and m_w[0] == pytest.approx(1.0)
    assert 1.99 < m_h[1] < 2.0 and 1.99 < m_w[1] < 2.0
    assert 9.8 < m_h[2] < 10.4 and 10.4 < m_w[2] < 11.1     # below 1/sin(5 deg) = 11.47
    niell = tropo_slant(39.6, 314.0, 10.0, 355, mapping="niell")
    secant = tropo_slant(39.6, 314.0, 10.0, 355)
    assert 0.0 < secant - niell < 1.0
    with pytest.raises(ValueError, match="mapping"):
        tropo_slant(39.6, 314.0, 10.0, 355, mapping="unb3")
