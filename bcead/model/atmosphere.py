"""Atmospheric delays: Klobuchar ionosphere (L1) and Saastamoinen troposphere.

Troposphere: zenith delays of Saastamoinen (1972) from a standard atmosphere (1013.25 hPa,
15 degC at sea level, lapse rate 6.5 K/km, relative humidity 70 %), as RTKLIB's single point
positioning uses them. Two mapping functions:

- ``"secant"`` (default): ``1 / sin(el)`` for both parts, RTKLIB's choice in its Saastamoinen
  option, so that single point positions can be compared with RTKLIB's;
- ``"niell"``: Niell (1996) hydrostatic (with seasonal and height terms) and wet mappings.

The authors' converter used a third variant (GPSTk NeillTropModel, dry zenith
``2.29951 exp(-1.16e-4 h)`` m, wet 0.1 m, hard-coded site; [BCE] examples/rnx_2_gtsam.cpp step
12); it is not reproduced here because their ``.gtsam`` files carry its values.

All angles are in degrees; heights in metres above the ellipsoid.
"""

from __future__ import annotations

import numpy as np

from bcead.constants import C_LIGHT

__all__ = ["klobuchar", "niell_mapping", "saastamoinen_zenith", "tropo_slant"]

_SEMI = 180.0  # degrees per semicircle


def klobuchar(alpha: np.ndarray, beta: np.ndarray, lat: np.ndarray, lon: np.ndarray,
              el: np.ndarray, az: np.ndarray, tow: np.ndarray) -> np.ndarray:
    """Klobuchar (IS-GPS-200 20.3.3.5.2.5) L1 ionospheric group delay, m (positive).

    Parameters
    ----------
    alpha, beta : array (4,)
        Broadcast coefficients (s, s/semicircle, ...; s, s/semicircle, ...).
    lat, lon : array, degrees
        Receiver geodetic latitude and longitude.
    el, az : array, degrees
        Satellite elevation and azimuth.
    tow : array, s
        GPS time of the receive time (seconds of week or of day; only ``mod 86400`` matters).
    """
    alpha = np.asarray(alpha, dtype=float)
    beta = np.asarray(beta, dtype=float)
    el_sc = np.asarray(el, dtype=float) / _SEMI
    az_rad = np.radians(az)
    psi = 0.0137 / (el_sc + 0.11) - 0.022                               # earth angle, sc
    lat_i = np.clip(np.asarray(lat) / _SEMI + psi * np.cos(az_rad), -0.416, 0.416)
    lon_i = np.asarray(lon) / _SEMI + psi * np.sin(az_rad) / np.cos(lat_i * np.pi)
    lat_m = lat_i + 0.064 * np.cos((lon_i - 1.617) * np.pi)            # geomagnetic, sc
    local = np.mod(4.32e4 * lon_i + np.asarray(tow, dtype=float), 86400.0)
    amplitude = np.maximum(np.polyval(alpha[::-1], lat_m), 0.0)
    period = np.maximum(np.polyval(beta[::-1], lat_m), 72000.0)
    x = 2.0 * np.pi * (local - 50400.0) / period
    slant = 1.0 + 16.0 * (0.53 - el_sc) ** 3
    cosine = np.where(np.abs(x) < 1.57, amplitude * (1.0 - x**2 / 2.0 + x**4 / 24.0), 0.0)
    return C_LIGHT * slant * (5e-9 + cosine)


def saastamoinen_zenith(lat: np.ndarray, height: np.ndarray, humidity: float = 0.7
                        ) -> tuple[np.ndarray, np.ndarray]:
    """Hydrostatic and wet zenith delays, m, of a standard atmosphere (Saastamoinen).

    Parameters
    ----------
    lat : array, degrees
    height : array, m (clamped to 0..10 km)
    humidity : float, default=0.7
        Relative humidity, 0..1.
    """
    h = np.clip(np.asarray(height, dtype=float), 0.0, 1e4)
    pressure = 1013.25 * (1.0 - 2.2557e-5 * h) ** 5.2568                 # hPa
    temperature = 15.0 - 6.5e-3 * h + 273.16                           # K
    vapour = 6.108 * humidity * np.exp((17.15 * temperature - 4684.0) / (temperature - 38.45))
    gravity = 1.0 - 0.00266 * np.cos(2.0 * np.radians(lat)) - 0.00028 * h / 1e3
    hydrostatic = 0.0022768 * pressure / gravity
    wet = 0.002277 * (1255.0 / temperature + 0.05) * vapour
    return hydrostatic, wet


# Niell (1996) coefficients at latitudes 15, 30, 45, 60, 75 degrees.
_NIELL_LAT = np.array([15.0, 30.0, 45.0, 60.0, 75.0])
_NIELL_HYD_AVG = np.array([
    [1.2769934e-3, 1.2683230e-3, 1.2465397e-3, 1.2196049e-3, 1.2045996e-3],
    [2.9153695e-3, 2.9152299e-3, 2.9288445e-3, 2.9022565e-3, 2.9024912e-3],
    [62.610505e-3, 62.837393e-3, 63.721774e-3, 63.824265e-3, 64.258455e-3]])
_NIELL_HYD_AMP = np.array([
    [0.0, 1.2709626e-5, 2.6523662e-5, 3.4000452e-5, 4.1202191e-5],
    [0.0, 2.1414979e-5, 3.0160779e-5, 7.2562722e-5, 11.723375e-5],
    [0.0, 9.0128400e-5, 4.3497037e-5, 84.795348e-5, 170.37206e-5]])
_NIELL_HEIGHT = (2.53e-5, 5.49e-3, 1.14e-3)
_NIELL_WET = np.array([
    [5.8021897e-4, 5.6794847e-4, 5.8118019e-4, 5.9727542e-4, 6.1641693e-4],
    [1.4275268e-3, 1.5138625e-3, 1.4572752e-3, 1.5007428e-3, 1.7599082e-3],
    [4.3472961e-2, 4.6729510e-2, 4.3908931e-2, 4.4626982e-2, 5.4736038e-2]])


def _marini(sin_el: np.ndarray, a, b, c) -> np.ndarray:
    """Normalised continued-fraction mapping (1 at zenith)."""
    return (1.0 + a / (1.0 + b / (1.0 + c))) / (sin_el + a / (sin_el + b / (sin_el + c)))


def niell_mapping(lat: np.ndarray, height: np.ndarray, el: np.ndarray, doy: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Niell hydrostatic and wet mapping functions.

    Parameters
    ----------
    lat : array, degrees; height : array, m; el : array, degrees; doy : array, day of year.
    """
    abs_lat = np.abs(np.asarray(lat, dtype=float))
    avg = [np.interp(abs_lat, _NIELL_LAT, row) for row in _NIELL_HYD_AVG]
    amp = [np.interp(abs_lat, _NIELL_LAT, row) for row in _NIELL_HYD_AMP]
    wet = [np.interp(abs_lat, _NIELL_LAT, row) for row in _NIELL_WET]
    phase = np.asarray(doy, dtype=float) - 28.0 + np.where(np.asarray(lat) < 0, 365.25 / 2, 0.0)
    season = np.cos(2.0 * np.pi * phase / 365.25)
    hyd = [m - a * season for m, a in zip(avg, amp, strict=True)]
    sin_el = np.sin(np.radians(el))
    height_term = (1.0 / sin_el - _marini(sin_el, *_NIELL_HEIGHT)) * np.asarray(height) / 1e3
    return _marini(sin_el, *hyd) + height_term, _marini(sin_el, *wet)


def tropo_slant(lat: np.ndarray, height: np.ndarray, el: np.ndarray, doy: np.ndarray, *,
                mapping: str = "secant", humidity: float = 0.7) -> np.ndarray:
    """Slant tropospheric delay, m (0 at or below the horizon and outside -100 m..10 km).

    Parameters
    ----------
    lat : array, degrees
        Geodetic latitude.
    height : array, m
        Ellipsoidal height.
    el : array, degrees
        Elevation.
    doy : array
        Day of year (used by the Niell mapping only).
    mapping : {"secant", "niell"}, default="secant"
    humidity : float, default=0.7
    """
    el = np.asarray(el, dtype=float)
    height = np.asarray(height, dtype=float)
    hydrostatic, wet = saastamoinen_zenith(lat, height, humidity)
    sin_el = np.sin(np.radians(np.maximum(el, 1e-3)))
    if mapping == "secant":
        slant = (hydrostatic + wet) / sin_el
    elif mapping == "niell":
        m_h, m_w = niell_mapping(lat, height, np.maximum(el, 1e-3), doy)
        slant = hydrostatic * m_h + wet * m_w
    else:
        raise ValueError(f"mapping must be 'secant' or 'niell', got {mapping!r}")
    usable = (el > 0.0) & (height >= -100.0) & (height <= 1e4)
    return np.where(usable, slant, 0.0)
