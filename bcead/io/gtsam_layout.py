"""Column layouts of ``.gtsam`` rows: detection by token count and value range, row checks.

See :mod:`bcead.io.gtsam_text` for the format. A layout is the tuple of extra columns, e.g.
``()`` (20 columns), ``("S1",)``, ``("SSI1", "elevation")``.
"""

from __future__ import annotations

from collections.abc import Sequence
from os import PathLike

import numpy as np
import pandas as pd

from bcead.constants import SECONDS_PER_WEEK
from bcead.errors import InputError

BASE_COLUMNS = ("week", "sow", "count", "system", "prn", "range", "phase", "rho", "cb", "rel",
                "grav_delay", "trop_slant", "iono_slant", "windup", "satPC", "satX", "satY",
                "satZ", "break_flag", "c1Del")
"""The 20 columns of a base ``.gtsam`` row, in file order."""
INT_COLUMNS = ("count", "prn", "break_flag", "SSI1")

RHO_RANGE = (1.8e7, 3.0e7)
"""Plausible GPS geometric range, m (about 2.0-2.6e7 above a 10 degree mask)."""
S1_RANGE = (10.0, 70.0)
"""Plausible C/N0, dB-Hz."""
SSI_RANGE = (1, 9)
ELEVATION_RANGE = (0.0, 90.0)

_RANGES = {"rho": RHO_RANGE, "S1": S1_RANGE, "SSI1": SSI_RANGE, "elevation": ELEVATION_RANGE}


def file_columns(layout: Sequence[str]) -> tuple[str, ...]:
    """File column order of a layout: signal metrics after ``phase``, elevation before
    ``break_flag``."""
    metrics = [c for c in layout if c in ("S1", "SSI1")]
    columns = list(BASE_COLUMNS[:7]) + metrics + list(BASE_COLUMNS[7:18])
    if "elevation" in layout:
        columns.append("elevation")
    return (*columns, *BASE_COLUMNS[18:])


def detect_layout(tokens: list[str], path: str | PathLike, line: int) -> tuple[str, ...]:
    """The layout of a first row ``tokens``; raise :class:`InputError` if none matches."""
    values = [_number(t) for t in tokens]
    n = len(tokens)
    candidates: list[tuple[str, ...]] = []
    if n == 20:
        candidates = [()]
    elif n == 21:
        candidates = [("elevation",), *[(m,) for m in ("S1", "SSI1")]]
    elif n == 22:
        candidates = [(a, "elevation") for a in ("S1", "SSI1")] + [("S1", "SSI1"), ("SSI1", "S1")]
    for layout in candidates:
        columns = file_columns(layout)
        if all(_in_range(c, values[i]) for i, c in enumerate(columns) if c in _RANGES):
            return _canonical(layout, columns)
    if not candidates:
        raise InputError(path, f"row has {n} tokens; a .gtsam row has 20, a _w_ss row 21 or 22",
                         line)
    raise InputError(path, f"row of {n} tokens matches no .gtsam layout: expected rho "
                           f"{RHO_RANGE} m at token 8 (or 9-10 after S1 {S1_RANGE} dB-Hz / SSI1 "
                           f"{SSI_RANGE}), and elevation {ELEVATION_RANGE} deg before break_flag",
                     line)


def _canonical(layout: tuple[str, ...], columns: tuple[str, ...]) -> tuple[str, ...]:
    """Keep the file order of the metrics (S1 before SSI1 or the reverse) in the layout."""
    return tuple(c for c in columns if c in layout)


def _number(token: str) -> float:
    try:
        return float(token)
    except ValueError:
        return float("nan")


def _in_range(column: str, value: float) -> bool:
    low, high = _RANGES[column]
    if not low <= value <= high:
        return False
    return column != "SSI1" or float(value).is_integer()


def row_problems(frame: pd.DataFrame, layout: Sequence[str]) -> tuple[int, str] | None:
    """First row (0-based) violating the layout, and why, or None."""
    checks: list[tuple[np.ndarray, str, str]] = [
        ((frame["system"] != "GPS").to_numpy(), "system", "token 4 must be 'GPS'")]
    for column in ("week", "count", "prn", "break_flag"):
        values = frame[column].to_numpy()
        checks.append((~_integral(values) | (values < 0), column, "must be a non-negative "
                                                                  "integer"))
    prn = frame["prn"].to_numpy()
    checks.append(((prn < 1) | (prn > 32), "prn", "must be 1-32"))
    sow = frame["sow"].to_numpy()
    checks.append(((sow < 0) | (sow >= SECONDS_PER_WEEK), "sow", "must be within [0, 604800) s"))
    for column in frame.columns:
        if column != "system":
            checks.append((~np.isfinite(frame[column].to_numpy()), column, "must be finite"))
    for column, (low, high) in _RANGES.items():
        if column == "rho" or column in layout:
            values = frame[column].to_numpy()
            out = (values < low) | (values > high)
            if column == "SSI1":
                out |= ~_integral(values)
            checks.append((out, column, f"must be within [{low:g}, {high:g}]"))
    first: tuple[int, str] | None = None
    for mask, column, what in checks:
        if mask.any() and (first is None or int(np.argmax(mask)) < first[0]):
            row = int(np.argmax(mask))
            first = (row, f"{column} {what}, found {frame[column].iloc[row]!s}")
    return first


def _integral(values: np.ndarray) -> np.ndarray:
    with np.errstate(invalid="ignore"):
        return np.isfinite(values) & (np.floor(values) == values)


def locate_bad_row(path: str | PathLike, layout: Sequence[str]) -> None:
    """Slow pass after a fast-parse failure: raise :class:`InputError` at the first bad line."""
    from bcead.files.compressed import open_text

    columns = file_columns(layout)
    with open_text(path) as stream:
        for number, line in enumerate(stream, start=1):
            tokens = line.split()
            if not tokens:
                continue
            if len(tokens) != len(columns):
                raise InputError(path, f"row has {len(tokens)} tokens, expected {len(columns)} "
                                       f"(layout {'+'.join(layout) or '20-column'})", number)
            for column, token in zip(columns, tokens, strict=True):
                if column != "system" and np.isnan(_number(token)):
                    raise InputError(path, f"{column} token {token!r} is not a number", number)
