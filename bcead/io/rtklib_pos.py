"""RTKLIB's solution format (``.pos``, latitude / longitude / height), as RTKLIB's ``outsol``
writes it, so that rtkplot, RTKLIB's ``readsol`` and the tools built on it read bcead's runs.

Header lines start with ``%``; each epoch is one line of fixed-width fields (RTKLIB 2.4.3
``solution.c``: ``outsolhead`` / ``outpos``, time format GPST week and seconds of week, 3
decimals), here cut after ``sdu``::

    %  GPST          latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   sde(m)   sdu(m)
    2032 500000.000   39.657349151  -79.954371339   291.2300   5   8   0.3123   0.2510   0.6672

- ``latitude(deg)``, ``longitude(deg)``, ``height(m)``: WGS-84 geodetic, ellipsoidal height.
- ``Q``: RTKLIB's quality flag (1 fix, 2 float, 3 SBAS, 4 DGPS, 5 single, 6 PPP). bcead
  solves one receiver with broadcast (or precise) orbits and clocks, no base station and no
  integer ambiguities: 5 (single) for every epoch, also for the batch estimators whose float
  ambiguities smooth the code.
- ``ns``: satellites in the fit at the epoch.
- ``sdn sde sdu`` (m): standard deviations of north, east, up; ``sdne sdeu sdun`` (m): the
  signed square roots of the covariances north-east, east-up, up-north (RTKLIB's ``sqvar``):
  the marginal covariance of the epoch's position rotated into its local frame; 0 where the
  run has no covariance (RTKLIB writes 0 then too).
- ``age(s)`` (age of differential corrections) and ``ratio`` (ambiguity ratio test): 0, as
  RTKLIB writes them for a single-receiver solution.
"""

from __future__ import annotations

from os import PathLike

import numpy as np
import pandas as pd

from bcead.files.atomic import write_text

__all__ = ["POS_QUALITY_SINGLE", "pos_text", "write_pos"]

POS_QUALITY_SINGLE = 5
"""RTKLIB's ``Q`` of a single-receiver solution without corrections (SOLQ_SINGLE)."""

_HEADER = ("%  {time:<12s} {lat:>14s} {lon:>14s} {h:>10s} {q:>3s} {ns:>3s} {sdn:>8s} {sde:>8s} "
           "{sdu:>8s} {sdne:>8s} {sdeu:>8s} {sdun:>8s} {age:>6s} {ratio:>6s}")
_LEGEND = ("% (lat/lon/height=WGS84/ellipsoidal,Q=1:fix,2:float,3:sbas,4:dgps,5:single,6:ppp,"
           "ns=# of satellites)")


def _signed_sqrt(values: np.ndarray) -> np.ndarray:
    """RTKLIB's ``sqvar``: ``sign(c) sqrt(|c|)`` of a covariance."""
    return np.sign(values) * np.sqrt(np.abs(values))


def pos_text(solution: pd.DataFrame, *, comments: tuple[str, ...] = ()) -> str:
    """The ``.pos`` text of a solution.

    Parameters
    ----------
    solution : DataFrame
        Per epoch: ``week``, ``tow`` (s), ``lat_deg``, ``lon_deg``, ``height_m``, ``ns``;
        optional ``cov_nn cov_ee cov_uu cov_ne cov_eu cov_un`` (m^2; 0 where absent).
    comments : tuple of str
        Header lines (program, inputs, estimator...), each written after ``% ``.
    """
    n = len(solution)

    def column(name: str) -> np.ndarray:
        return (solution[name].to_numpy(float) if name in solution.columns else np.zeros(n))

    cov = {k: np.nan_to_num(column(f"cov_{k}")) for k in ("nn", "ee", "uu", "ne", "eu", "un")}
    sd = [np.sqrt(np.maximum(cov[k], 0.0)) for k in ("nn", "ee", "uu")]
    sq = [_signed_sqrt(cov[k]) for k in ("ne", "eu", "un")]
    week = solution["week"].to_numpy(np.int64)
    tow = solution["tow"].to_numpy(float)
    lat, lon, h = (solution[c].to_numpy(float) for c in ("lat_deg", "lon_deg", "height_m"))
    ns = solution["ns"].to_numpy(np.int64)
    lines = [f"% {c}" for c in comments] + [_LEGEND, _HEADER.format(
        time="GPST", lat="latitude(deg)", lon="longitude(deg)", h="height(m)", q="Q", ns="ns",
        sdn="sdn(m)", sde="sde(m)", sdu="sdu(m)", sdne="sdne(m)", sdeu="sdeu(m)",
        sdun="sdun(m)", age="age(s)", ratio="ratio")]
    lines += [f"{week[k]:4d} {tow[k]:10.3f} {lat[k]:14.9f} {lon[k]:14.9f} {h[k]:10.4f} "
              f"{POS_QUALITY_SINGLE:3d} {ns[k]:3d} {sd[0][k]:8.4f} {sd[1][k]:8.4f} "
              f"{sd[2][k]:8.4f} {sq[0][k]:8.4f} {sq[1][k]:8.4f} {sq[2][k]:8.4f} "
              f"{0.0:6.2f} {0.0:6.1f}" for k in range(n)]
    return "\n".join(lines) + "\n"


def write_pos(solution: pd.DataFrame, path: str | PathLike, *,
              comments: tuple[str, ...] = ()) -> None:
    """Write :func:`pos_text` to ``path`` atomically."""
    write_text(path, pos_text(solution, comments=comments))
