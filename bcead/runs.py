"""The estimators' trajectory file: CSV ``week,tow,x,y,z,clock`` (ECEF m), one row per epoch."""

from __future__ import annotations

import io
from os import PathLike
from pathlib import Path

import numpy as np
import pandas as pd

from bcead.errors import InputError
from bcead.files.text import check_last_line, read_text

__all__ = ["TRAJECTORY_COLUMNS", "epoch_seconds", "read_trajectory"]

TRAJECTORY_COLUMNS = ("week", "tow", "x", "y", "z")
"""Required columns (``clock`` is optional for evaluation)."""

SECONDS_PER_WEEK = 604_800.0

MAX_RADIUS_M = 1.0e8
"""Largest ECEF distance of an estimate from the Earth's centre, m (beyond every GNSS orbit):
anything farther is a corrupt file, not a position."""

MAX_WEEK = 100_000
"""GPS weeks are counted from 1980 (about 2,400 in 2026); larger values are corrupt."""

_EXPECTED = "a CSV trajectory with the header 'week,tow,x,y,z,clock'"
_HEADER = f"expected {_EXPECTED}"


def read_trajectory(path: str | PathLike) -> pd.DataFrame:
    """Read and check a trajectory CSV.

    Parameters
    ----------
    path : str or PathLike
        CSV with a header line naming at least ``week, tow, x, y, z`` (s, m).

    Returns
    -------
    pandas.DataFrame
        The rows, with ``week`` as int64 and the other columns as float64.

    Raises
    ------
    InputError
        Binary, Parquet or non-UTF-8 files, a last line cut off
        (:func:`bcead.files.text.check_last_line`), missing columns, non-numeric or non-finite
        values (with the 1-based line), positions farther than :data:`MAX_RADIUS_M` from the
        Earth's centre, no rows.
    """
    text = _text_of(Path(path))
    check_last_line(path, text, _EXPECTED)
    try:
        frame = pd.read_csv(io.StringIO(text), dtype=str, keep_default_na=False)
    except pd.errors.EmptyDataError:
        raise InputError(path, f"empty file, {_HEADER}") from None
    except pd.errors.ParserError as exc:
        raise InputError(path, f"not a CSV trajectory ({exc})") from None
    missing = [c for c in TRAJECTORY_COLUMNS if c not in frame.columns]
    if missing:
        raise InputError(path, f"no column {', '.join(repr(c) for c in missing)} in the header; "
                               f"{_HEADER}", line=1)
    if frame.empty:
        raise InputError(path, "no trajectory rows after the header")
    out = pd.DataFrame(index=frame.index)
    for name in [*TRAJECTORY_COLUMNS, *(["clock"] if "clock" in frame.columns else [])]:
        values = pd.to_numeric(frame[name].str.strip(), errors="coerce").to_numpy(float)
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            raise InputError(path, f"column '{name}' has the non-numeric or non-finite value "
                                   f"{frame[name].iloc[bad[0]]!r}", line=int(bad[0]) + 2)
        out[name] = values
    if not np.all(out["week"] == np.round(out["week"])):
        bad = int(np.flatnonzero(out["week"] != np.round(out["week"]))[0])
        raise InputError(path, "column 'week' must hold integers", line=bad + 2)
    _check_ranges(out, path)
    out["week"] = out["week"].astype("int64")
    return out.reset_index(drop=True)


def _text_of(path: Path) -> str:
    """The file as text; folders, binary, Parquet and non-UTF-8 files are rejected."""
    try:
        return read_text(path, _EXPECTED)
    except InputError as exc:
        if exc.message.startswith("is a Parquet file"):
            exc = InputError(path, f"{exc.message} (per-epoch errors or an observation table?), "
                                   "as bcead estimate --out writes", exc.line)
        raise exc from None


def _check_ranges(frame: pd.DataFrame, path) -> None:
    """Week in [0, MAX_WEEK), position within MAX_RADIUS_M of the Earth's centre."""
    week = frame["week"].to_numpy()
    xyz = frame[["x", "y", "z"]].to_numpy()
    radius = np.hypot(np.hypot(xyz[:, 0], xyz[:, 1]), xyz[:, 2])  # no overflow at 1e300
    checks = ((~((week >= 0) & (week < MAX_WEEK)), f"week outside [0, {MAX_WEEK})",
               lambda k: f"{week[k]:g}"),
              (~(radius <= MAX_RADIUS_M),
               f"position x, y, z farther than {MAX_RADIUS_M:.0e} m from the Earth's centre",
               lambda k: ", ".join(f"{v:g}" for v in xyz[k])))
    for bad, what, value in checks:
        rows = np.flatnonzero(bad)
        if rows.size:
            raise InputError(path, f"{what} in {rows.size} row(s), first {value(rows[0])}",
                             line=int(rows[0]) + 2)


def epoch_seconds(frame: pd.DataFrame, *, use_week: bool) -> np.ndarray:
    """Time of each row, s: ``week * 604800 + tow`` if ``use_week``, else ``tow``."""
    tow = frame["tow"].to_numpy(float)
    if not use_week:
        return tow
    return frame["week"].to_numpy(float) * SECONDS_PER_WEEK + tow
