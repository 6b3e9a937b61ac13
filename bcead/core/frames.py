"""The local level frame (east, north, up) at ECEF points: the one ENU rotation of the core.

:func:`level_frames` gives the rotation; :func:`enu_of` applies it to differences (term by term,
so the result is the same to the bit as the closed formulas it replaced). The evaluation's ENU
(:mod:`bcead.evaluate.enu`) is pymap3d's, as the paper's evaluation uses the same WGS-84 frame.

Examples
--------
>>> import numpy as np
>>> origin = np.array([6378137.0, 0.0, 0.0])
>>> enu_of(origin + np.array([[0.0, 1.0, 0.0]]), origin).round(12).tolist()
[[1.0, 0.0, 0.0]]
"""

from __future__ import annotations

import numpy as np
import pymap3d

__all__ = ["enu_of", "level_frames"]


def level_frames(positions: np.ndarray) -> np.ndarray:
    """(N, 3, 3) rows east, north, up (ECEF unit vectors) of the local level frame at each
    ECEF ``position``."""
    lat, lon, _ = pymap3d.ecef2geodetic(positions[:, 0], positions[:, 1], positions[:, 2],
                                        deg=False)
    lat, lon = np.reshape(lat, -1), np.reshape(lon, -1)
    sl, cl, so, co = np.sin(lat), np.cos(lat), np.sin(lon), np.cos(lon)
    zero = np.zeros_like(lat)
    return np.stack([np.stack([-so, co, zero], axis=1),
                     np.stack([-sl * co, -sl * so, cl], axis=1),
                     np.stack([cl * co, cl * so, sl], axis=1)], axis=1)


def enu_of(points: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """(N, 3) east-north-up of ECEF ``points`` about ``origin`` (one (3,) or per row (N, 3))."""
    origin = np.broadcast_to(origin, points.shape)
    frame = level_frames(origin)
    d = points - origin
    east = frame[:, 0, 0] * d[:, 0] + frame[:, 0, 1] * d[:, 1]  # the east row has no z
    north = frame[:, 1, 0] * d[:, 0] + frame[:, 1, 1] * d[:, 1] + frame[:, 1, 2] * d[:, 2]
    up = frame[:, 2, 0] * d[:, 0] + frame[:, 2, 1] * d[:, 1] + frame[:, 2, 2] * d[:, 2]
    return np.stack([east, north, up], axis=1)
