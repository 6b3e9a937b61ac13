"""RINEX 2.11 GPS navigation writer: broadcast ephemeris records as ``read_nav`` reads them.

One record per row of a frame whose columns are named as georinex names them (``SVclockBias``,
``sqrtA``, ``Toe``, ...), plus ``prn`` and ``toc`` (time of clock, continuous GPS seconds).
Numbers are written ``D19.12`` (Fortran, mantissa in [0.1, 1)), the header carries the Klobuchar
``ION ALPHA`` / ``ION BETA`` and ``LEAP SECONDS`` lines. Layout: RINEX 2.11 (Gurtner & Estey
2007), Table A4.
"""

from __future__ import annotations

import datetime as dt
from os import PathLike

import numpy as np
import pandas as pd

from bcead.files.atomic import write_text

__all__ = ["ORBIT_FIELDS", "fortran_d", "write_rinex2_nav"]

ORBIT_FIELDS = (
    ("IODE", "Crs", "DeltaN", "M0"),
    ("Cuc", "Eccentricity", "Cus", "sqrtA"),
    ("Toe", "Cic", "Omega0", "Cis"),
    ("Io", "Crc", "omega", "OmegaDot"),
    ("IDOT", "CodesL2", "GPSWeek", "L2Pflag"),
    ("SVacc", "health", "TGD", "IODC"),
    ("TransTime", "FitIntvl"),
)
"""The seven broadcast-orbit lines of a RINEX 2 GPS record, in order."""
_CLOCK = ("SVclockBias", "SVclockDrift", "SVclockDriftRate")
_GPS_EPOCH = dt.datetime(1980, 1, 6)


def fortran_d(value: float, width: int = 19, decimals: int = 12) -> str:
    """Format a number as Fortran ``D`` with a mantissa in [0.1, 1).

    Examples
    --------
    >>> fortran_d(-1.32108107209e-4)
    '-0.132108107209D-03'
    >>> fortran_d(0.0)
    ' 0.000000000000D+00'
    """
    if not np.isfinite(value):
        raise ValueError(f"cannot write the non-finite value {value} in a navigation record")
    if value == 0.0:
        mantissa, exponent = 0.0, 0
    else:
        exponent = int(np.floor(np.log10(abs(value)))) + 1
        mantissa = value / 10.0**exponent
        if round(abs(mantissa), decimals) >= 1.0:
            mantissa, exponent = mantissa / 10.0, exponent + 1
    text = f"{mantissa:.{decimals}f}"
    sign = "-" if text.startswith("-") else " "
    digits = text.lstrip("-")
    out = f"{sign}{digits}D{'-' if exponent < 0 else '+'}{abs(exponent):02d}"
    return out.rjust(width)


def _header(ion_alpha, ion_beta, leap_seconds: int | None, comments: tuple[str, ...],
            date: str) -> list[str]:
    def line(body: str, label: str) -> str:
        return f"{body:<60}{label}"

    out = [line(f"{2.11:9.2f}{'':11}N: GPS NAV DATA", "RINEX VERSION / TYPE"),
           line(f"{'bcead':<20}{'bcead':<20}{date:<20}", "PGM / RUN BY / DATE")]
    out += [line(c[:60], "COMMENT") for c in comments]
    if ion_alpha is not None and ion_beta is not None:
        for values, label in ((ion_alpha, "ION ALPHA"), (ion_beta, "ION BETA")):
            out.append(line("  " + "".join(fortran_d(v, 12, 4) for v in values), label))
    if leap_seconds is not None:
        out.append(line(f"{int(leap_seconds):6d}", "LEAP SECONDS"))
    out.append(line("", "END OF HEADER"))
    return out


def _record(row: pd.Series) -> list[str]:
    when = _GPS_EPOCH + dt.timedelta(seconds=float(row["toc"]))
    first = (f"{int(row['prn']):2d} {when.year % 100:02d} {when.month:2d} {when.day:2d} "
             f"{when.hour:2d} {when.minute:2d}{when.second + when.microsecond / 1e6:5.1f}"
             + "".join(fortran_d(float(row[c])) for c in _CLOCK))
    lines = [first]
    for names in ORBIT_FIELDS:
        lines.append("   " + "".join(fortran_d(float(row.get(n, 0.0))) for n in names))
    return lines


def write_rinex2_nav(records: pd.DataFrame, path: str | PathLike, *, ion_alpha=None,
                     ion_beta=None, leap_seconds: int | None = 18,
                     comments: tuple[str, ...] = ()) -> None:
    """Write GPS broadcast ephemerides as a RINEX 2.11 navigation file, atomically.

    Parameters
    ----------
    records : pandas.DataFrame
        One row per record: ``prn``, ``toc`` (continuous GPS s) and the fields of
        :data:`ORBIT_FIELDS` and ``SVclockBias/SVclockDrift/SVclockDriftRate`` (s, s/s, s/s^2;
        angles in rad, rad/s; ``Toe`` and ``TransTime`` in seconds of week). Missing orbit fields
        are written as 0.
    path : str or PathLike
        Output file.
    ion_alpha, ion_beta : sequence of 4 floats, optional
        Klobuchar coefficients for the header.
    leap_seconds : int or None, default=18
    comments : tuple of str
        ``COMMENT`` lines (60 characters each at most).
    """
    missing = [c for c in ("prn", "toc", *_CLOCK, "sqrtA", "Toe") if c not in records.columns]
    if missing:
        raise ValueError(f"navigation records lack the columns {missing}")
    first = _GPS_EPOCH + dt.timedelta(seconds=float(records["toc"].min())) if len(records) \
        else _GPS_EPOCH
    lines = _header(ion_alpha, ion_beta, leap_seconds, tuple(comments),
                    first.strftime("%Y%m%d %H%M%S") + " GPS")
    ordered = records.sort_values(["toc", "prn"], kind="stable")
    for _, row in ordered.iterrows():
        lines += _record(row)
    write_text(path, "\n".join(lines) + "\n")
