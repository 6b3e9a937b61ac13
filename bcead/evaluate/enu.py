"""East-North-Up coordinates about a fixed origin, WGS-84 (pymap3d).

The paper's evaluation ([BCE] examples/make_plots/utils/get_stats.m) puts the ENU origin at the
first reference point of a drive and rotates reference and estimate with the same WGS-84 rotation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pymap3d

__all__ = ["WGS84", "Origin", "ecef_to_enu", "origin_from_ecef"]

WGS84 = pymap3d.Ellipsoid.from_name("wgs84")
"""The WGS-84 ellipsoid (a = 6378137 m, 1/f = 298.257223563)."""


@dataclass(frozen=True)
class Origin:
    """A local-level origin.

    Attributes
    ----------
    ecef : tuple of float
        ECEF X, Y, Z of the origin, m.
    lat, lon : float
        Geodetic latitude and longitude, degrees (WGS-84).
    height : float
        Ellipsoidal height, m.
    """

    ecef: tuple[float, float, float]
    lat: float
    lon: float
    height: float

    def as_dict(self) -> dict[str, object]:
        """The origin as plain JSON-ready values."""
        return {"ecef": list(self.ecef), "lat_deg": self.lat, "lon_deg": self.lon,
                "height_m": self.height}


def origin_from_ecef(xyz: np.ndarray) -> Origin:
    """Return the geodetic origin of one ECEF point.

    Parameters
    ----------
    xyz : array_like, shape (3,)
        ECEF X, Y, Z, m.
    """
    x, y, z = (float(v) for v in np.asarray(xyz, dtype=float).reshape(3))
    lat, lon, height = pymap3d.ecef2geodetic(x, y, z, ell=WGS84, deg=True)
    return Origin((x, y, z), float(lat), float(lon), float(height))


def ecef_to_enu(xyz: np.ndarray, origin: Origin) -> np.ndarray:
    """Rotate ECEF points into the East-North-Up frame of ``origin``.

    Parameters
    ----------
    xyz : array_like, shape (N, 3)
        ECEF X, Y, Z, m.
    origin : Origin
        The local-level origin.

    Returns
    -------
    numpy.ndarray, shape (N, 3)
        East, North, Up, m.
    """
    xyz = np.asarray(xyz, dtype=float).reshape(-1, 3)
    e, n, u = pymap3d.ecef2enu(xyz[:, 0], xyz[:, 1], xyz[:, 2], origin.lat, origin.lon,
                               origin.height, ell=WGS84, deg=True)
    return np.column_stack([np.asarray(e, float), np.asarray(n, float), np.asarray(u, float)])
