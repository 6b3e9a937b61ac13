"""The authors' preprocessed ``.gtsam`` observation files ([BCE] examples/rnx_2_gtsam.cpp).

One row per satellite per epoch, whitespace separated, 20 tokens::

    week sow count GPS prn range phase rho cb rel grav_delay trop_slant iono_slant windup satPC
    satX satY satZ break_flag c1Del

The ``_w_ss`` variant has one or two extra columns, whose layout no released code documents. The
likely positions (by the GPSTk TypeID order) are a signal metric ``S1`` (C/N0, dB-Hz) or ``SSI1``
(RINEX digit 1-9) right after ``phase``, and ``elevation`` (deg) right before ``break_flag``. The
layout is detected from the first row by token count and value ranges (``rho`` 1.8e7-3.0e7 m,
``S1`` 10-70, ``SSI1`` an integer 1-9, ``elevation`` 0-90), and every row is then checked
against it: a row that matches neither layout is an error naming its line.

:func:`gtsam_to_table` maps the rows to the observation table (:mod:`bcead.obs`); the authors'
reader formulas stay recoverable from it (see :func:`gtsam_to_table`).
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from os import PathLike
from pathlib import Path

import numpy as np
import pandas as pd

from bcead.constants import SECONDS_PER_WEEK
from bcead.errors import InputError
from bcead.files.atomic import atomic_path
from bcead.files.compressed import compression_of, damaged_stream
from bcead.files.fixedfmt import fixed_chars, needed_width, text_chars
from bcead.io.gtsam_layout import (
    BASE_COLUMNS,
    INT_COLUMNS,
    detect_layout,
    file_columns,
    locate_bad_row,
    row_problems,
)

__all__ = ["AUTHORS_NOMINAL_ECEF", "BASE_COLUMNS", "gtsam_to_table", "read_gtsam_rows",
           "write_gtsam"]

log = logging.getLogger(__name__)

AUTHORS_NOMINAL_ECEF = (856514.1467, -4843013.0689, 4047939.8237)
"""The fixed nominal point ("greenhouse" station) of the WVU files, ECEF m (reference 1.5)."""


def read_gtsam_rows(path: str | PathLike) -> pd.DataFrame:
    """Read a ``.gtsam`` / ``_w_ss.gtsam`` file into a frame of named columns.

    Parameters
    ----------
    path : str or PathLike
        The file (plain or gzip/bz2/zip compressed).

    Returns
    -------
    pandas.DataFrame
        Columns :data:`BASE_COLUMNS` plus ``S1`` / ``SSI1`` / ``elevation`` when present;
        ``week``, ``count``, ``prn``, ``break_flag`` (and ``SSI1``) as integers, ``system`` the
        string ``GPS``. ``attrs``: ``source`` (name), ``path``, ``format`` (``"gtsam"``),
        ``layout`` (the extra columns), ``lines`` (1-based file line of each row, or None when
        rows are contiguous from line ``first_line``), ``first_line``.

    Raises
    ------
    InputError
        Empty file, a row with the wrong token count (e.g. a partial last row), a non-numeric
        token, or a row whose values match neither layout; the message names the line.
    """
    path = Path(path)
    first, first_number = _first_row(path)
    layout = detect_layout(first, path, first_number)
    columns = file_columns(layout)
    dtypes = {c: (str if c == "system" else np.float64) for c in columns}
    with damaged_stream(path):
        try:
            # one sentinel column more than the layout: with exactly as many names as tokens,
            # pandas would turn a surplus leading token into the index instead of failing;
            # only a missing token is NaN (a spelled-out 'nan' fails the parse: its line named)
            frame = pd.read_csv(path, sep=r"\s+", header=None, names=[*columns, "_"],
                                dtype=dtypes, skip_blank_lines=False, keep_default_na=False,
                                na_values=[""], engine="c",
                                encoding="utf-8-sig", encoding_errors="replace",
                                compression=compression_of(path))
        except (ValueError, pd.errors.ParserError) as exc:
            locate_bad_row(path, layout)  # raises with the line; reaching here: found none
            raise InputError(path, f"not a .gtsam file ({exc})") from None
    if frame["_"].notna().any():
        locate_bad_row(path, layout)
    frame = frame.drop(columns="_")
    blank = frame.isna().all(axis=1).to_numpy()
    partial = frame.isna().any(axis=1).to_numpy() & ~blank
    if partial.any():
        row = int(np.argmax(partial))
        found = int(frame.iloc[row].notna().sum())
        raise InputError(path, f"row has {found} tokens, expected {len(columns)} "
                               f"(layout {_layout_name(layout)}); a partial or truncated row",
                         row + 1)
    numbers = np.flatnonzero(~blank) + 1
    frame = frame.loc[~blank].reset_index(drop=True)
    problem = row_problems(frame, layout)
    if problem is not None:
        row, what = problem
        raise InputError(path, f"row does not fit the {_layout_name(layout)} layout detected "
                               f"on line {first_number}: {what}", int(numbers[row]))
    for column in INT_COLUMNS:
        if column in frame:
            frame[column] = frame[column].astype(np.int16 if column == "prn" else np.int64)
    frame["week"] = frame["week"].astype(np.int32)
    contiguous = len(numbers) == 0 or numbers[-1] - numbers[0] + 1 == len(numbers)
    frame.attrs = {"source": path.name, "path": str(path), "format": "gtsam",
                   "layout": list(layout),
                   "first_line": int(numbers[0]), "lines": None if contiguous else numbers.tolist()}
    return frame


def _first_row(path: Path) -> tuple[list[str], int]:
    from bcead.files.compressed import open_text

    with open_text(path) as stream:
        for number, line in enumerate(stream, start=1):
            if line.strip():
                return line.split(), number
    raise InputError(path, "file is empty; expected rows of 20 (or 21-22) whitespace-separated "
                           "tokens")


def _layout_name(layout: Sequence[str]) -> str:
    return "+".join(layout) if layout else "20-column"


def write_gtsam(rows: pd.DataFrame, path: str | PathLike) -> None:
    """Write rows (the columns of :func:`read_gtsam_rows`) as a ``.gtsam`` file, atomically.

    ``sow`` and every real-valued column are written ``fixed`` with 12 decimals as the authors'
    converter does; ``week``, ``count``, ``prn`` as integers; ``S1``/``SSI1``/``elevation``
    columns, when present, go to their ``_w_ss`` positions.

    Raises
    ------
    ValueError
        Missing columns.
    """
    layout = [c for c in ("S1", "SSI1", "elevation") if c in rows.columns]
    columns = file_columns(layout)
    missing = [c for c in columns if c not in rows.columns]
    if missing:
        raise ValueError(f"rows lack columns {missing}")
    n = len(rows)
    parts = []
    for column in columns:
        if column == "system":
            block = text_chars(rows[column].astype(str).to_numpy(), 3)
        else:
            decimals = 0 if column in ("week", "count", "prn") else 12
            values = rows[column].to_numpy(dtype=np.float64)
            block = fixed_chars(values, decimals, needed_width(values, decimals))
        parts += [block, np.full((n, 1), ord(" "), dtype=np.uint8)]
    parts[-1] = np.full((n, 1), ord("\n"), dtype=np.uint8)
    with atomic_path(path) as tmp:
        tmp.write_bytes(np.hstack(parts).tobytes() if n else b"")


def gtsam_to_table(rows: pd.DataFrame, nominal: Sequence[float],
                   source: str | PathLike | None = None) -> pd.DataFrame:
    """Build the observation table from ``.gtsam`` rows.

    Parameters
    ----------
    rows : pandas.DataFrame
        Output of :func:`read_gtsam_rows`.
    nominal : sequence of 3 float
        The fixed nominal receiver point the file was made about, ECEF m
        (:data:`AUTHORS_NOMINAL_ECEF` for the WVU files).
    source : str or PathLike, optional
        Name for messages and ``attrs["source"]`` (default ``rows.attrs["source"]``).

    Returns
    -------
    pandas.DataFrame
        The observation table (:func:`bcead.obs.conform`): ``epoch`` = count, ``pseudorange`` =
        range, ``phase`` = phase (m), ``code_bias`` = c1Del, ``sat_clock`` = cb, ``relativity`` =
        rel, ``shapiro`` = grav_delay, ``tropo`` = trop_slant, ``iono`` = iono_slant,
        ``sat_pco`` = satPC, ``windup`` (rad), ``sat_x/y/z``, ``rx_x/y/z`` = nominal, ``snr`` =
        S1 (or SSI1 as 6 n + 3 dB-Hz), ``arc`` = one global id per (prn, break_flag) in order of
        first appearance, elevation/azimuth (deg, geodetic) from the nominal point. The authors'
        reader quantities are then ``rho_c = |sat - rx| - sat_clock + relativity + shapiro +
        tropo - iono - sat_pco``, ``range_c = pseudorange - code_bias`` and ``phase_c = phase -
        0.017 windup``.

    Raises
    ------
    InputError
        ``count`` is not 0-based and consecutive in file order, or one count has two times.
    """
    import pymap3d

    from bcead.constants import GPS_L1_WAVELENGTH
    from bcead.obs import conform, validate

    where = source if source is not None else rows.attrs.get("path", rows.attrs.get("source"))
    _check_epochs(rows, where)
    nominal = np.asarray(nominal, dtype=np.float64).reshape(3)
    sat = rows[["satX", "satY", "satZ"]].to_numpy(dtype=np.float64)
    lat, lon, height = pymap3d.ecef2geodetic(*nominal)
    azimuth, elevation, _ = pymap3d.ecef2aer(sat[:, 0], sat[:, 1], sat[:, 2], lat, lon, height)
    geometric = np.linalg.norm(sat - nominal, axis=1)
    discrepancy = float(np.max(np.abs(geometric - rows["rho"].to_numpy()), initial=0.0))
    if discrepancy > 1.0:
        log.warning("%s: |sat - nominal| differs from the file's rho by up to %.3f m; is the "
                    "nominal point the one the file was made about?", where, discrepancy)
    snr = rows["S1"].to_numpy(float) if "S1" in rows else (
        6.0 * rows["SSI1"].to_numpy(float) + 3.0 if "SSI1" in rows else np.nan)
    arc_key = rows["prn"].astype(np.int64) * 1_000_000 + rows["break_flag"].astype(np.int64)
    order = np.lexsort((rows["prn"].to_numpy(), rows["count"].to_numpy()))
    arc = np.empty(len(rows), dtype=np.int64)
    arc[order] = pd.factorize(arc_key.to_numpy()[order])[0]
    table = pd.DataFrame({
        "epoch": rows["count"], "week": rows["week"], "tow": rows["sow"], "system": "G",
        "prn": rows["prn"], "sat": [f"G{p:02d}" for p in rows["prn"].tolist()],
        "pseudorange": rows["range"], "phase": rows["phase"], "snr": snr,
        "sat_x": sat[:, 0], "sat_y": sat[:, 1], "sat_z": sat[:, 2], "sat_clock": rows["cb"],
        "relativity": rows["rel"], "code_bias": rows["c1Del"], "iono": rows["iono_slant"],
        "tropo": rows["trop_slant"], "shapiro": rows["grav_delay"], "sat_pco": rows["satPC"],
        "windup": rows["windup"], "wavelength": GPS_L1_WAVELENGTH, "elevation": elevation,
        "azimuth": azimuth, "arc": arc, "rx_x": nominal[0], "rx_y": nominal[1],
        "rx_z": nominal[2]})
    table.attrs = {"source": Path(str(where)).name, "format": "gtsam", "time_system": "GPS",
                   "nominal": nominal.tolist(), "layout": list(rows.attrs.get("layout", [])),
                   "elevation_mask_deg": 10.0,  # applied by the authors' converter
                   "rho_max_discrepancy_m": discrepancy,
                   # the authors' own signal column: SSI1 kept as 6 n + 3 (an affine map, so
                   # BCE-AD's standardised feature is the digit itself)
                   "cn0_from_ssi": {"rows": len(rows) if "SSI1" in rows and "S1" not in rows
                                    else 0, "of": len(rows), "kept": True}}
    table = conform(table, where)
    validate(table, where)
    return table


def _check_epochs(rows: pd.DataFrame, where) -> None:
    count = rows["count"].to_numpy()
    if len(count) == 0:
        raise InputError(where, "no rows")
    step = np.diff(count)
    bad = np.flatnonzero((step < 0) | (step > 1))
    if count[0] != 0 or len(bad):
        k = 0 if count[0] != 0 else int(bad[0]) + 1
        raise InputError(where, f"count {count[k]} follows {count[k - 1] if k else 'nothing'}: "
                                "count must start at 0 and increase by 0 or 1 row to row",
                         _line(rows, k))
    time = rows["week"].to_numpy(np.float64) * SECONDS_PER_WEEK + rows["sow"].to_numpy()
    starts = np.r_[0, np.flatnonzero(step) + 1]
    within = np.repeat(time[starts], np.diff(np.r_[starts, len(time)]))
    if np.any(time != within) or np.any(np.diff(time[starts]) <= 0):
        k = int(np.argmax(time != within)) if np.any(time != within) else int(
            starts[np.argmax(np.diff(time[starts]) <= 0) + 1])
        raise InputError(where, "rows of one count must share one time, and times must "
                                "increase with count", _line(rows, k))


def _line(rows: pd.DataFrame, k: int) -> int | None:
    lines = rows.attrs.get("lines")
    if lines is not None:
        return int(lines[k])
    first = rows.attrs.get("first_line")
    return None if first is None else int(first) + k
