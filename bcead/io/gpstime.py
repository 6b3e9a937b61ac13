"""Calendar dates to GPS week and seconds of week, exactly, in integer 100-ns ticks.

RINEX epochs carry seconds with 7 decimals; keeping time as integer ticks of 100 ns until the
final division makes a written-then-read time stamp come back bit-identical. Time systems other
than GPS are shifted to GPS time here (GLONASS via UTC and the leap seconds, BeiDou by 14 s).
"""

from __future__ import annotations

import numpy as np

from bcead.constants import SECONDS_PER_DAY

TICKS_PER_SECOND = 10_000_000
"""Ticks of 100 ns in one second (RINEX epochs have 7 decimals)."""
TICKS_PER_WEEK = 7 * SECONDS_PER_DAY * TICKS_PER_SECOND

# GPS - UTC in seconds, from the date it took effect (IERS bulletins C; none since 2017).
_LEAP_TABLE = (
    ((1981, 7, 1), 1), ((1982, 7, 1), 2), ((1983, 7, 1), 3), ((1985, 7, 1), 4),
    ((1988, 1, 1), 5), ((1990, 1, 1), 6), ((1991, 1, 1), 7), ((1992, 7, 1), 8),
    ((1993, 7, 1), 9), ((1994, 7, 1), 10), ((1996, 1, 1), 11), ((1997, 7, 1), 12),
    ((1999, 1, 1), 13), ((2006, 1, 1), 14), ((2009, 1, 1), 15), ((2012, 7, 1), 16),
    ((2015, 7, 1), 17), ((2017, 1, 1), 18),
)

GPS_TIME_SYSTEMS = frozenset({"GPS", "GAL", "QZS", "IRN"})
"""Time systems that run in step with GPS time (Galileo, QZSS and NavIC are steered to it)."""
BDT_OFFSET_S = 14
"""GPS time minus BeiDou time, seconds."""
GLONASS_UTC_OFFSET_S = 3 * 3600
"""GLONASS time (UTC(SU)) minus UTC, seconds."""


def days_from_gps_epoch(year, month, day) -> np.ndarray:
    """Days since 1980-01-06 of proleptic-Gregorian dates (vectorised).

    Parameters
    ----------
    year, month, day : int or array_like of int
        Calendar date (4-digit year, month 1-12, day 1-31).
    """
    y = np.asarray(year, dtype=np.int64) - (np.asarray(month) <= 2)
    m = np.asarray(month, dtype=np.int64)
    era = np.floor_divide(y, 400)
    yoe = y - era * 400
    doy = (153 * (m + np.where(m > 2, -3, 9)) + 2) // 5 + np.asarray(day, dtype=np.int64) - 1
    doe = yoe * 365 + yoe // 4 - yoe // 100 + doy
    return era * 146097 + doe - 719468 - 3657  # 3657 days from 1970-01-01 to 1980-01-06


def civil_from_days(days) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Inverse of :func:`days_from_gps_epoch`: (year, month, day) arrays."""
    z = np.asarray(days, dtype=np.int64) + 3657 + 719468
    era = np.floor_divide(z, 146097)
    doe = z - era * 146097
    yoe = (doe - doe // 1460 + doe // 36524 - doe // 146096) // 365
    doy = doe - (365 * yoe + yoe // 4 - yoe // 100)
    mp = (5 * doy + 2) // 153
    day = doy - (153 * mp + 2) // 5 + 1
    month = np.where(mp < 10, mp + 3, mp - 9)
    year = yoe + era * 400 + (month <= 2)
    return year, month, day


def leap_seconds(year, month, day) -> np.ndarray:
    """GPS - UTC in seconds on the given UTC dates (table up to the 2017-01-01 leap second)."""
    days = days_from_gps_epoch(year, month, day)
    starts = days_from_gps_epoch(*np.array([d for d, _ in _LEAP_TABLE]).T)
    values = np.array([0] + [v for _, v in _LEAP_TABLE])
    return values[np.searchsorted(starts, days, side="right")]


def ticks_from_calendar(year, month, day, hour, minute, second_ticks) -> np.ndarray:
    """Ticks (100 ns) since the GPS epoch of calendar times in the same time scale."""
    days = days_from_gps_epoch(year, month, day)
    seconds = days * SECONDS_PER_DAY + np.asarray(hour, np.int64) * 3600 + \
        np.asarray(minute, np.int64) * 60
    return seconds * TICKS_PER_SECOND + np.asarray(second_ticks, dtype=np.int64)


def to_gps_ticks(ticks: np.ndarray, time_system: str, leap: int | None = None) -> np.ndarray:
    """Shift ticks counted in ``time_system`` to GPS time.

    Parameters
    ----------
    ticks : ndarray of int64
        100-ns ticks since 1980-01-06 00:00 of the time scale ``time_system``.
    time_system : str
        RINEX time system code: GPS, GAL, QZS, IRN, BDT or GLO.
    leap : int, optional
        GPS - UTC, s, for GLO; default from the built-in table at each epoch's date.

    Raises
    ------
    ValueError
        For an unknown time system.
    """
    ticks = np.asarray(ticks, dtype=np.int64)
    if time_system in GPS_TIME_SYSTEMS:
        return ticks
    if time_system == "BDT":
        return ticks + BDT_OFFSET_S * TICKS_PER_SECOND
    if time_system == "GLO":
        utc = ticks - GLONASS_UTC_OFFSET_S * TICKS_PER_SECOND
        if leap is None:
            days = np.floor_divide(utc, SECONDS_PER_DAY * TICKS_PER_SECOND)
            leap_s = leap_seconds(*civil_from_days(days))
        else:
            leap_s = np.int64(leap)
        return utc + leap_s * TICKS_PER_SECOND
    raise ValueError(f"unknown time system '{time_system}', expected one of "
                     f"{sorted(GPS_TIME_SYSTEMS | {'BDT', 'GLO'})}")


def week_tow(gps_ticks: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """GPS week (int32) and seconds of week (float64) of GPS ticks."""
    gps_ticks = np.asarray(gps_ticks, dtype=np.int64)
    week = np.floor_divide(gps_ticks, TICKS_PER_WEEK)
    tow = (gps_ticks - week * TICKS_PER_WEEK) / TICKS_PER_SECOND
    return week.astype(np.int32), tow


def ticks_from_week_tow(week, tow) -> np.ndarray:
    """GPS ticks of (week, seconds of week), rounded to the nearest 100 ns."""
    return (np.asarray(week, dtype=np.int64) * TICKS_PER_WEEK
            + np.rint(np.asarray(tow, dtype=np.float64) * TICKS_PER_SECOND).astype(np.int64))
