"""Reference trajectories: the WVU ``truth/drive_N.xyz`` files and smartLoc ground truth.

``drive_N.xyz`` holds four whitespace-separated columns ``sow X Y Z``: GPS seconds of week and
ECEF position in metres (RTK, 10 Hz with gaps). The file carries no GPS week.
"""

from __future__ import annotations

import zipfile
from os import PathLike
from pathlib import Path

import numpy as np
import pandas as pd

from bcead.constants import SECONDS_PER_WEEK
from bcead.errors import InputError
from bcead.files.compressed import compression_of, damaged_stream, open_text
from bcead.files.text import check_last_line, reject_binary

EARTH_RADIUS_RANGE = (6.2e6, 6.6e6)
"""ECEF radius of a ground or near-ground vehicle, m (catches swapped or unit-less columns)."""


def read_reference(path: str | PathLike, fmt: str = "xyz") -> pd.DataFrame:
    """Read a reference trajectory.

    Parameters
    ----------
    path : str or PathLike
        The trajectory file.
    fmt : {"xyz", "smartloc"}, default="xyz"
        ``xyz``: ``sow X Y Z`` rows; ``smartloc``: ``point3`` records (``week`` 0, relative time).

    Returns
    -------
    pandas.DataFrame
        ``tow`` (s), ``x, y, z`` (ECEF m), plus ``week`` when the source has it; rows in strictly
        increasing time.

    Raises
    ------
    InputError
        A last line cut off (:func:`bcead.files.text.check_last_line`; smartLoc: its field count
        only), rows without exactly 4 numbers, non-finite values, positions off the Earth's surface,
        time stamps that do not increase.
    """
    reject_binary(path, "a reference trajectory (text)")
    if fmt not in ("xyz", "smartloc"):
        raise InputError(None, f"reference format '{fmt}' is not 'xyz' or 'smartloc'")
    path = Path(path)
    _check_complete(path, fmt)
    if fmt == "smartloc":
        from bcead.io.smartloc import read_smartloc_truth

        return read_smartloc_truth(path)
    if path.is_file() and path.stat().st_size == 0:
        raise InputError(path, "file is empty; expected rows 'sow X Y Z'")
    with damaged_stream(path):
        try:
            # a fifth sentinel column: with exactly as many names as tokens, pandas would turn
            # a surplus leading token into the index instead of failing
            table = pd.read_csv(path, sep=r"\s+", header=None,
                                names=["tow", "x", "y", "z", "_"], dtype=np.float64,
                                skip_blank_lines=False, engine="c", encoding="utf-8-sig",
                                encoding_errors="replace", compression=compression_of(path))
        except (ValueError, pd.errors.ParserError) as exc:
            _locate(path)
            raise InputError(path, f"not rows 'sow X Y Z' ({exc})") from None
    if table["_"].notna().any():
        _locate(path)
    table = table.drop(columns="_")
    blank = table.isna().all(axis=1).to_numpy()
    if blank.any():
        _reject_text_nan_rows(path, np.flatnonzero(blank) + 1)
    numbers = np.flatnonzero(~blank) + 1
    table = table.loc[~blank].reset_index(drop=True)
    values = table.to_numpy()
    radius = np.linalg.norm(values[:, 1:], axis=1)
    problems = [(~np.isfinite(values).all(axis=1), "expected 4 finite numbers 'sow X Y Z'"),
                ((radius < EARTH_RADIUS_RANGE[0]) | (radius > EARTH_RADIUS_RANGE[1]),
                 f"ECEF radius outside {EARTH_RADIUS_RANGE} m"),
                ((values[:, 0] < 0) | (values[:, 0] >= SECONDS_PER_WEEK),
                 "sow must be within [0, 604800)"),
                (np.r_[False, np.diff(values[:, 0]) <= 0], "time does not increase")]
    for mask, what in sorted(problems, key=lambda p: np.argmax(p[0]) if p[0].any() else 1e18):
        if mask.any():
            k = int(np.argmax(mask))
            raise InputError(path, f"{what}, found {values[k].tolist()}", int(numbers[k]))
    if table.empty:
        raise InputError(path, "no rows 'sow X Y Z'")
    table.attrs = {"source": path.name, "format": "xyz", "time_system": "GPS"}
    return table


def _check_complete(path: Path, fmt: str) -> None:
    """The last line of the file (of a zip's ground-truth member) is complete."""
    if not path.is_file():
        return
    from bcead.io.sniff import TRUTH_MEMBER

    try:
        with open_text(path, TRUTH_MEMBER if fmt == "smartloc" else None) as stream:
            text = stream.read()
    except (OSError, EOFError, ValueError, zipfile.BadZipFile):
        return  # a damaged archive: the reader says so
    expected = "rows 'sow X Y Z'" if fmt == "xyz" else "smartLoc point3 records"
    check_last_line(path, text, expected, decimals=fmt == "xyz")


def _reject_text_nan_rows(path: Path, numbers: np.ndarray) -> None:
    """Rows read as all-NaN are blank lines (skipped) or spelled-out ``nan`` values (rejected,
    as a row with one ``nan`` is)."""
    wanted = set(int(n) for n in numbers)
    with open_text(path) as stream:
        for number, line in enumerate(stream, start=1):
            if number in wanted and line.strip():
                raise InputError(path, f"expected 4 finite numbers 'sow X Y Z', found "
                                       f"{line.strip()[:80]!r}", number)


def _locate(path: Path) -> None:
    with open_text(path) as stream:
        for number, line in enumerate(stream, start=1):
            tokens = line.split()
            if not tokens:
                continue
            try:
                [float(t) for t in tokens]
            except ValueError:
                raise InputError(path, f"expected 4 numbers 'sow X Y Z', found {line.strip()!r}",
                                 number) from None
            if len(tokens) != 4:
                raise InputError(path, f"expected 4 numbers 'sow X Y Z', found {len(tokens)}",
                                 number)


STATIC_FORMAT = "static"
"""``attrs["format"]`` of a static reference (:func:`static_reference`)."""


def static_reference(xyz, source: str = "--static-reference") -> pd.DataFrame:
    """A static reference: one known ECEF position (a surveyed station), valid at every epoch.

    Parameters
    ----------
    xyz : str or sequence of 3 floats
        ``"X,Y,Z"`` (m, as on the command line) or the three coordinates.
    source : str
        Where the position comes from, named in errors (the option or the dataset key).

    Returns
    -------
    pandas.DataFrame
        One row ``tow`` (NaN: any time), ``x, y, z``; ``attrs["format"]`` is
        :data:`STATIC_FORMAT`. :func:`reference_at` repeats it at the epochs to score.

    Raises
    ------
    InputError
        Not three finite numbers, or a point off the Earth's surface.

    Examples
    --------
    >>> static_reference("856514.1467,-4843013.0689,4047939.8237")[["x", "y", "z"]].shape
    (1, 3)
    """
    values: list[float] = []
    try:
        parts = xyz.split(",") if isinstance(xyz, str) else list(xyz)
        values = [float(v) for v in parts]
    except (TypeError, ValueError):
        pass
    if len(values) != 3 or not np.isfinite(values).all():
        raise InputError(None, f"{source} {xyz!r}: expected three ECEF coordinates in metres, "
                               "X,Y,Z")
    radius = float(np.linalg.norm(values))
    if not EARTH_RADIUS_RANGE[0] <= radius <= EARTH_RADIUS_RANGE[1]:
        raise InputError(None, f"{source} {xyz!r}: ECEF radius {radius:.0f} m is outside "
                               f"{EARTH_RADIUS_RANGE} m (a point on the Earth's surface, in m)")
    frame = pd.DataFrame({"tow": [np.nan], "x": [values[0]], "y": [values[1]],
                          "z": [values[2]]})
    frame.attrs = {"source": source, "format": STATIC_FORMAT, "time_system": "any"}
    return frame


def is_static(reference: pd.DataFrame) -> bool:
    """Whether ``reference`` is a :func:`static_reference`."""
    return reference.attrs.get("format") == STATIC_FORMAT


def reference_at(reference: pd.DataFrame, week: np.ndarray, tow: np.ndarray) -> pd.DataFrame:
    """``reference`` itself, or a static one repeated at every ``(week, tow)`` (with a ``week``
    column, so that it pairs with each of those epochs exactly)."""
    if not is_static(reference):
        return reference
    n = len(tow)
    out = pd.DataFrame({"week": np.asarray(week, dtype=np.int64),
                        "tow": np.asarray(tow, dtype=float),
                        **{c: np.full(n, float(reference[c].iloc[0])) for c in "xyz"}})
    out.attrs = dict(reference.attrs)
    return out
