"""libRSF's urban GNSS datasets: smartLoc, smartLoc-RTKLIB, Chemnitz City and UrbanNav.

Each line is one record, whitespace separated, named by its first token (libRSF at the pinned
commit d54801a; the ``readme.txt`` of each dataset)::

    pseudorange3 t rho var satX satY satZ satID satSys elevation cn0   (11 tokens)
    range3       t rho var satX satY satZ satID satSys elevation cn0   (11 tokens, same layout)
    odom3        t vx vy vz wx wy wz var_vx var_vy var_vz var_wx var_wy var_wz  (14 tokens)
    imu          t ax ay az wx wy wz var_ax ... var_wz                   (14 tokens, UrbanNav)
    point3       t x y z c11 ... c33                                     (14 tokens, ground truth)

Pseudoranges are already corrected for the atmosphere and the satellite clock; ``var`` is a
variance (m^2) in every readme at the pinned commit; times ``t`` are seconds of the file's own time
base (smartLoc: from the drive's start), so ``week`` is 0 and ``tow`` is ``t``. ``satSys`` is a bit
code: 1 GPS, 2 SBAS, 4 GLONASS, 8 Galileo, 16 QZSS, 32 BeiDou. An epoch is the set of pseudoranges
with one identical time stamp. The Chemnitz City and smartLoc-RTKLIB readmes name the
pseudorange record ``range3`` in their list of types and ``pseudorange3`` in its layout; both labels
are read. The Chemnitz City readme warns that no C/N0 was recorded: a C/N0 of 0 is read as not
recorded (NaN), as no tracked signal has one. The ``odom3`` records are the recording's odometry
(:func:`read_smartloc_input`, :class:`bcead.odometry.Odometry`); records of libRSF's other sensor
types (IMU, ...; :data:`SKIPPED_RECORDS`) are skipped and counted in the log and in ``attrs``.

Older layouts are rejected with a message saying which one it is, since the system cannot be
inferred: the pre-2022 smartLoc ``pseudorange3`` lines without ``satSys`` (10 tokens) and the 2018
Chemnitz City ``range3`` lines (9 tokens: a standard deviation, no system, no C/N0).

A zip archive is read through its ``*Input*`` member for pseudoranges and its ``*GT*`` member for
the ground truth (:func:`bcead.files.compressed.zip_member`), as libRSF ships UrbanNav.
"""

from __future__ import annotations

import logging
from os import PathLike
from pathlib import Path

import numpy as np
import pandas as pd

from bcead.errors import InputError
from bcead.files.compressed import compression_of, damaged_stream, open_member, open_text
from bcead.io.sniff import INPUT_MEMBER, TRUTH_MEMBER
from bcead.odometry import COLUMNS as ODOMETRY_COLUMNS
from bcead.odometry import Odometry, first_violation

log = logging.getLogger(__name__)

SYSTEM_CODES = {1: "G", 2: "S", 4: "R", 8: "E", 16: "J", 32: "C"}
"""smartLoc ``satSys`` bit codes to RINEX system letters."""
PSEUDORANGE_RECORDS = ("pseudorange3", "range3")
"""Labels of the pseudorange record (one layout)."""
SKIPPED_RECORDS = ("odom2", "odom2diff", "odom3", "odom3radar", "odom3laser", "odom3vio", "imu",
                   "pressure", "pressure_diff", "pseudorange2", "range2", "range_lm2",
                   "range_lm3", "point2radar", "bearing_range_id_2", "loop")
"""libRSF's other sensor record types (``src/Types.cpp`` at the pinned commit): skipped."""
RECORDS = (*PSEUDORANGE_RECORDS, "point3", *SKIPPED_RECORDS)
"""Every record name the reader accepts."""
_TOKENS = {"pseudorange3": 11, "range3": 11, "odom3": 14, "point3": 14}
_OLD_LAYOUTS = {("pseudorange3", 10): "the pre-2022 smartLoc layout without the satellite-system "
                                      "column, which this reader cannot map to a system",
                ("range3", 9): "the 2018 Chemnitz City layout with a standard deviation and no "
                               "satellite-system or C/N0 column, which this reader cannot map "
                               "to a system"}
_PSEUDORANGE = ("tow", "pseudorange", "pr_variance", "sat_x", "sat_y", "sat_z", "sat_id",
                "sat_sys", "elevation", "snr")
_ODOMETRY = ODOMETRY_COLUMNS[1:]
_POINT = ("tow", "x", "y", "z", *(f"c{i}{j}" for i in range(1, 4) for j in range(1, 4)))
_LAYOUTS = {"pseudorange3": _PSEUDORANGE, "odom3": _ODOMETRY, "point3": _POINT}
RAW_COLUMNS = ("week", "tow", "system", "prn", "sat", "pseudorange", "pr_variance", "sat_x",
               "sat_y", "sat_z", "elevation", "snr")
"""Columns of :func:`read_smartloc`, in order."""


def read_smartloc(path: str | PathLike) -> pd.DataFrame:
    """The pseudorange records of a libRSF input file (:func:`read_smartloc_input`'s first)."""
    return read_smartloc_input(path)[0]


def read_smartloc_input(path: str | PathLike) -> tuple[pd.DataFrame, Odometry | None]:
    """Read the pseudorange records (``pseudorange3`` / ``range3``) of a libRSF input file and
    its ``odom3`` odometry (one pass over the file).

    Parameters
    ----------
    path : str or PathLike
        The ``*_Input.txt`` file (plain or compressed), or a zip archive holding it.

    Returns
    -------
    pandas.DataFrame
        Columns :data:`RAW_COLUMNS`: ``week`` 0, ``tow`` the file's time (s), ``system`` letter,
        ``prn`` (the file's satellite id), ``sat`` (e.g. ``G05``), ``pseudorange`` (m,
        corrected), ``pr_variance`` (m^2), satellite ECEF ``sat_x/y/z`` (m), ``elevation``
        (deg), ``snr`` (C/N0, dB-Hz; NaN where the file has 0, not recorded); in file order.
        ``attrs``: ``source``, ``format`` (``"smartloc"``), ``time_system`` (``"relative"``),
        ``odometry_records``, ``truth_records``, ``skipped_records`` (count per skipped name).
    Odometry or None
        The ``odom3`` records (:func:`read_smartloc_odometry`), None if the file has none.

    Raises
    ------
    InputError
        Unknown record names, wrong token counts, non-numeric or out-of-range values, unknown
        system codes, pseudorange or odometry times going backwards, or a satellite twice in one
        epoch.
    """
    path = Path(path)
    tokens = _tokens(path, INPUT_MEMBER)
    values, numbers, counts = _select(tokens, path, PSEUDORANGE_RECORDS)
    if values.empty:
        raise InputError(path, "no pseudorange3 (or range3) records")
    _check_pseudoranges(values, numbers, path)
    system = values["sat_sys"].astype(np.int64).map(SYSTEM_CODES).to_numpy()
    prn = values["sat_id"].to_numpy().astype(np.int64)
    sat = pd.Series(system).str.cat(pd.Series(prn).astype(str).str.zfill(2)).to_numpy()
    snr = values["snr"].to_numpy()
    frame = pd.DataFrame({
        "week": np.zeros(len(values), dtype=np.int32), "tow": values["tow"].to_numpy(),
        "system": system.astype(object), "prn": prn.astype(np.int16), "sat": sat.astype(object),
        **{c: values[c].to_numpy() for c in RAW_COLUMNS[5:-1]},
        "snr": np.where(snr == 0, np.nan, snr)})
    duplicated = frame.duplicated(["tow", "sat"]).to_numpy()
    if duplicated.any():
        k = int(np.argmax(duplicated))
        raise InputError(path, f"satellite {sat[k]} appears twice at time {frame['tow'][k]}",
                         int(numbers[k]))
    skipped = {name: counts[name] for name in SKIPPED_RECORDS
               if counts.get(name) and name != "odom3"}
    if skipped:
        log.info("%s: skipped %s non-GNSS records", path.name,
                 ", ".join(f"{n} {name}" for name, n in skipped.items()))
    if (snr == 0).any():
        log.info("%s: %d pseudoranges without C/N0 (0 in the file)", path.name, (snr == 0).sum())
    frame.attrs = {"source": path.name, "format": "smartloc", "time_system": "relative",
                   "odometry_records": counts.get("odom3", 0),
                   "truth_records": counts.get("point3", 0), "skipped_records": skipped}
    return frame, _odometry(tokens, path)


def read_smartloc_truth(path: str | PathLike) -> pd.DataFrame:
    """Read the ``point3`` ground-truth records: columns ``week`` (0), ``tow``, ``x, y, z``
    (ECEF m); other record kinds are ignored. A zip archive is read through its ``*GT*``
    member."""
    path = Path(path)
    values, numbers, _ = _records(path, ("point3",), TRUTH_MEMBER)
    if values.empty:
        raise InputError(path, "no point3 (ground truth) records")
    step = np.diff(values["tow"].to_numpy())
    bad = np.flatnonzero(step <= 0)
    if len(bad):
        what = "go backwards" if step[bad[0]] < 0 else "repeat"
        raise InputError(path, f"point3 time stamps {what}; expected strictly increasing times",
                         int(numbers[bad[0] + 1]))
    out = pd.DataFrame({"week": np.zeros(len(values), dtype=np.int32),
                        **{c: values[c].to_numpy() for c in ("tow", "x", "y", "z")}})
    out.attrs = {"source": path.name, "format": "smartloc", "time_system": "relative"}
    return out


def read_smartloc_odometry(path: str | PathLike) -> Odometry | None:
    """Read the ``odom3`` records (None if there are none): ``week`` 0, ``tow``, body
    velocities (m/s), turn rates (rad/s) and their variances (:mod:`bcead.odometry`), checked
    (finite, strictly increasing times, variances >= 0, a car's speeds and turn rates), an
    error naming the line."""
    path = Path(path)
    return _odometry(_tokens(path, INPUT_MEMBER), path)


def _odometry(tokens: pd.DataFrame, path: Path) -> Odometry | None:
    values, numbers, _ = _select(tokens, path, ("odom3",))
    if values.empty:
        return None
    frame = values.reset_index(drop=True)
    frame.insert(0, "week", np.zeros(len(frame), dtype=np.int32))
    bad = first_violation(frame)
    if bad is not None:
        raise InputError(path, f"odom3 {bad[1]}", int(numbers[bad[0]]))
    return Odometry(frame, path.name)


def _records(path: Path, labels: tuple[str, ...],
             member: str) -> tuple[pd.DataFrame, np.ndarray, dict[str, int]]:
    """Parse every line; return the numeric frame of the records named ``labels`` (one layout),
    their line numbers, and the count of every record name."""
    return _select(_tokens(path, member), path, labels)


def _select(table: pd.DataFrame, path: Path, labels: tuple[str, ...]
            ) -> tuple[pd.DataFrame, np.ndarray, dict[str, int]]:
    """The numeric frame of the records named ``labels`` among the lines' tokens ``table``,
    their line numbers, and the count of every record name."""
    kind = table[0]
    blank = kind.isna().to_numpy()
    unknown = ~blank & ~kind.isin(RECORDS).to_numpy()
    if unknown.any():
        k = int(np.argmax(unknown))
        raise InputError(path, f"unknown record {kind[k]!r}; expected one of "
                               f"{list(RECORDS[:3])} or a skipped libRSF sensor record "
                               f"{list(SKIPPED_RECORDS)}", k + 1)
    counts = {str(name): int(n) for name, n in kind[~blank].value_counts(sort=False).items()}
    tokens = table.notna().sum(axis=1).to_numpy()
    mask = kind.isin(labels).to_numpy()
    numbers = np.flatnonzero(mask) + 1
    wrong = mask & (tokens != np.array([_TOKENS.get(k, 0) for k in kind.fillna("")]))
    if wrong.any():
        k = int(np.argmax(wrong))
        name, found = kind[k], int(tokens[k])
        old = _OLD_LAYOUTS.get((name, found))
        hint = f" ({old})" if old else ""
        raise InputError(path, f"{name} record has {found} tokens, expected "
                               f"{_TOKENS[name]}{hint}", k + 1)
    columns = _LAYOUTS[labels[0]]
    block = table.loc[mask, 1:len(columns)]
    numeric = block.apply(pd.to_numeric, errors="coerce")
    bad = numeric.isna().to_numpy() | ~np.isfinite(numeric.to_numpy(dtype=float))
    if bad.any():
        row, col = np.argwhere(bad)[0]
        raise InputError(path, f"{kind[numbers[row] - 1]} {columns[col]} "
                               f"{block.iat[row, col]!r} is not a finite number",
                         int(numbers[row]))
    numeric.columns = list(columns)
    return numeric.astype(np.float64), numbers, counts


def _tokens(path: Path, member: str) -> pd.DataFrame:
    """Every line split into at most 14 string tokens (column 0 the record name)."""
    if not path.is_file():
        raise FileNotFoundError(2, "No such file", str(path))
    if path.stat().st_size == 0:
        raise InputError(path, "file is empty; expected libRSF records")
    compression = compression_of(path)
    # only a missing token is NaN: a spelled-out 'nan' or a record named 'NA' stays a token
    # (pandas' default NA strings would make it a missing token, a wrong token count)
    options = dict(sep=r"\s+", header=None, names=range(15), dtype=str, skip_blank_lines=False,
                   keep_default_na=False, na_values=[""], engine="c", encoding="utf-8-sig",
                   encoding_errors="replace")
    with damaged_stream(path):
        try:
            if compression == "zip":
                with open_member(path, member) as stream:
                    table = pd.read_csv(stream, **options)
            else:
                table = pd.read_csv(path, compression=compression, **options)
        except (ValueError, pd.errors.ParserError) as exc:
            _locate_long_line(path, member)
            raise InputError(path, f"not libRSF records ({exc})") from None
        except pd.errors.EmptyDataError:
            raise InputError(path, "file is empty; expected libRSF records") from None
    if table[14].notna().any():
        _locate_long_line(path, member)
    return table


def _check_pseudoranges(values: pd.DataFrame, lines: np.ndarray, path: Path) -> None:
    sat_id, tow = values["sat_id"].to_numpy(), values["tow"].to_numpy()
    snr, elevation = values["snr"].to_numpy(), values["elevation"].to_numpy()
    checks = [
        (~np.isin(values["sat_sys"].to_numpy(), list(SYSTEM_CODES)), "sat_sys",
         f"satellite system code must be one of {sorted(SYSTEM_CODES)}"),
        ((sat_id < 1) | (sat_id > 999) | (sat_id != np.floor(sat_id)), "sat_id",
         "satellite id must be an integer 1-999"),
        (values["pr_variance"].to_numpy() < 0, "pr_variance", "variance must be >= 0"),
        (values["pseudorange"].to_numpy() <= 0, "pseudorange", "pseudorange must be positive"),
        (np.abs(elevation) > 90, "elevation", "elevation must be within [-90, 90] deg"),
        ((snr < 0) | (snr > 100), "snr", "C/N0 must be within [0, 100] dB-Hz"),
        (tow < 0, "tow", "time stamp must be >= 0"),
        (np.r_[False, np.diff(tow) < 0], "tow", "pseudorange3 time stamps go backwards"),
    ]
    first = None
    for mask, column, what in checks:
        if mask.any() and (first is None or np.argmax(mask) < first[0]):
            row = int(np.argmax(mask))
            first = (row, f"{what}, found {values[column].iloc[row]:g}")
    if first is not None:
        raise InputError(path, first[1], int(lines[first[0]]))


def _locate_long_line(path: Path, member: str) -> None:
    with open_text(path, member) as stream:
        for number, line in enumerate(stream, start=1):
            if len(line.split()) > 14:
                raise InputError(path, f"record has {len(line.split())} tokens, at most 14 "
                                       "expected", number)
