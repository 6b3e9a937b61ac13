"""The tidy observation table: one row per epoch x satellite, the only input of every estimator.

Every reader (RINEX + ephemerides, the authors' ``.gtsam`` files, smartLoc) produces this table, so
the estimators never see a file format. It is a :class:`pandas.DataFrame` with the columns of
:data:`COLUMNS`, sorted by ``(epoch, system, prn)``, stored as Parquet.

Sign conventions (corrections in metres, each kept separately so any model can be rebuilt)::

    pseudorange = |sat - rx| + clock_rx - sat_clock + relativity + code_bias + iono + tropo
                  + shapiro - sat_pco + noise
    phase       = |sat - rx| + clock_rx - sat_clock + relativity - iono + tropo
                  + shapiro - sat_pco + windup * wavelength / (2 pi) + ambiguity + noise

``sat_x/y/z`` is the satellite position at transmit time, already rotated into the ECEF frame of
the receive time (Sagnac), so ``|sat - rx|`` is the geometric range. ``relativity`` is the periodic
relativistic term expressed as a range, ``+2 r.v / c``. ``code_bias`` is the satellite group delay
seen by the L1 C/A code (``c * TGD`` with broadcast clocks, the P1-C1 / P1-P2 DCB term with precise
clocks, the authors' ``c1Del`` in ``.gtsam`` files). :func:`code_correction` and
:func:`phase_correction` return the bracketed sums.

Table attributes (``table.attrs``, kept in the Parquet metadata): ``source`` (file names),
``format``, ``time_system`` (``"GPS"`` or ``"relative"``), ``nominal`` (ECEF of a fixed nominal
point, or absent), ``elevation_mask_deg``; ``odometry``: the recording's odometry records
(:class:`bcead.odometry.Odometry`), when it has them, stored in the same file; from observation
files, ``cn0_from_ssi`` (``{"rows", "of", "kept"}``: measurements whose only signal strength is
the RINEX digit, its ``6 SSI + 3`` dB-Hz in ``snr`` only where ``kept``, else NaN;
``table.cn0_from_ssi``) and, for the ionosphere-free combination, ``code_noise_factor`` /
``phase_noise_factor`` (:mod:`bcead.model.combination`).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from os import PathLike
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from bcead import odometry as odo
from bcead.constants import (  # noqa: F401 (C_LIGHT, GPS_L1_HZ: re-exported)
    C_LIGHT,
    GPS_L1_HZ,
    GPS_L1_WAVELENGTH,
    SECONDS_PER_WEEK,
)
from bcead.errors import InputError
from bcead.files.jsonio import json_default
from bcead.files.parquet import write_parquet


@dataclass(frozen=True)
class Column:
    """One column of the observation table."""

    name: str
    dtype: str
    unit: str
    doc: str
    nullable: bool = False


COLUMNS: tuple[Column, ...] = (
    Column("epoch", "int64", "-", "0-based index of the epoch; consecutive in time order"),
    Column("week", "int32", "week", "GPS week (0 for relative time stamps)"),
    Column("tow", "float64", "s", "GPS seconds of week of the receive time (or relative time)"),
    Column("system", "str", "-", "constellation letter: G R E C J S"),
    Column("prn", "int16", "-", "satellite number within its system"),
    Column("sat", "str", "-", "satellite id, e.g. 'G05'"),
    Column("pseudorange", "float64", "m", "raw L1 code pseudorange"),
    Column("phase", "float64", "m", "raw L1 carrier phase x wavelength", True),
    Column("doppler", "float64", "Hz", "L1 Doppler", True),
    Column("snr", "float64", "dB-Hz", "carrier-to-noise density ratio (NaN where unknown)", True),
    Column("lli", "int8", "-", "RINEX loss-of-lock indicator of the phase (0 if none)"),
    Column("pr_variance", "float64", "m^2", "code variance given by the source", True),
    Column("sat_x", "float64", "m", "satellite ECEF X at transmit time, receive-time frame"),
    Column("sat_y", "float64", "m", "satellite ECEF Y at transmit time, receive-time frame"),
    Column("sat_z", "float64", "m", "satellite ECEF Z at transmit time, receive-time frame"),
    Column("sat_clock", "float64", "m", "c x satellite clock offset (without relativity)"),
    Column("relativity", "float64", "m", "periodic relativistic term, +2 r.v/c"),
    Column("code_bias", "float64", "m", "satellite code bias of L1 C/A (c TGD or DCB term)"),
    Column("iono", "float64", "m", "L1 slant ionospheric group delay (positive)"),
    Column("tropo", "float64", "m", "slant tropospheric delay (positive)"),
    Column("shapiro", "float64", "m", "gravitational (Shapiro) delay"),
    Column("sat_pco", "float64", "m", "satellite antenna phase-centre offset on the line of sight"),
    Column("windup", "float64", "rad", "carrier-phase wind-up"),
    Column("wavelength", "float64", "m", "carrier wavelength of the phase"),
    Column("elevation", "float64", "deg", "elevation seen from rx_x/y/z (geodetic)"),
    Column("azimuth", "float64", "deg", "azimuth from north, clockwise, seen from rx_x/y/z"),
    Column("arc", "int64", "-", "global carrier-phase arc id (-1 where there is no phase)"),
    Column("rx_x", "float64", "m", "a-priori receiver ECEF X used for the modelled terms"),
    Column("rx_y", "float64", "m", "a-priori receiver ECEF Y"),
    Column("rx_z", "float64", "m", "a-priori receiver ECEF Z"),
)

COLUMN_NAMES: tuple[str, ...] = tuple(c.name for c in COLUMNS)
_BY_NAME = {c.name: c for c in COLUMNS}


@dataclass(frozen=True)
class PhysicalRange:
    """Values a quantity of the table can physically take (checked on every read and write)."""

    what: str
    columns: tuple[str, ...]
    low: float
    high: float
    unit: str
    why: str


PHYSICAL_RANGES: tuple[PhysicalRange, ...] = (
    PhysicalRange("satellite distance from the Earth's centre", ("sat_x", "sat_y", "sat_z"),
                  2.0e7, 4.6e7, "m", "GLONASS 25,500 km to inclined geosynchronous (BeiDou IGSO, "
                  "QZSS) 42,164 km +- eccentricity"),
    PhysicalRange("pseudorange", ("pseudorange",), 1.0e7, 5.0e7, "m",
                  "ground-to-MEO ranges 19,100-25,900 km, to geosynchronous satellites up to "
                  "41,700 km, plus a receiver clock offset of a few ms"),
    PhysicalRange("elevation", ("elevation",), -90.0, 90.0, "deg", "an angle above the horizon"),
    PhysicalRange("C/N0", ("snr",), 0.0, 100.0, "dB-Hz",
                  "receivers track at 10-60 dB-Hz; NaN where not given"),
)
"""Physical ranges of the table's columns: values outside them are corrupt, not measurements."""


def conform(frame: pd.DataFrame, source: str | PathLike | None = None) -> pd.DataFrame:
    """Return ``frame`` with the table's columns in order, cast to their dtypes, sorted.

    Missing optional columns are filled: nullable ones with NaN, ``lli`` with 0, corrections
    (``shapiro``, ``sat_pco``, ``windup``, ``code_bias``, ...) with 0 when absent, ``arc`` with -1.
    Raises :class:`InputError` naming the missing required columns.
    """
    out = frame.copy()
    defaults = {"lli": 0, "arc": -1, "wavelength": GPS_L1_WAVELENGTH}
    zero_filled = ("sat_clock", "relativity", "code_bias", "iono", "tropo", "shapiro",
                   "sat_pco", "windup")
    for col in COLUMNS:
        if col.name in out.columns:
            continue
        if col.nullable:
            out[col.name] = np.nan
        elif col.name in defaults:
            out[col.name] = defaults[col.name]
        elif col.name in zero_filled:
            out[col.name] = 0.0
    missing = [c for c in COLUMN_NAMES if c not in out.columns]
    if missing:
        raise InputError(source, f"observation table lacks required columns {missing}")
    out = out[list(COLUMN_NAMES)]
    for col in COLUMNS:
        if col.dtype == "str":
            out[col.name] = out[col.name].astype(str).astype(object)
        else:
            out[col.name] = out[col.name].astype(col.dtype)
    out = out.sort_values(["epoch", "system", "prn"], kind="stable").reset_index(drop=True)
    out.attrs = dict(frame.attrs)
    return out


def validate(table: pd.DataFrame, source: str | PathLike | None = None) -> None:
    """Check the table's columns, dtypes, ordering and value ranges; raise :class:`InputError`."""
    _check_columns(list(table.columns), source)
    for col in COLUMNS:
        series = table[col.name]
        if col.dtype != "str" and str(series.dtype) != col.dtype:
            raise InputError(source, f"column '{col.name}' has dtype {series.dtype}, "
                                     f"expected {col.dtype}")
        if not col.nullable and col.dtype == "float64" and not np.isfinite(series).all():
            raise InputError(source, f"column '{col.name}' has non-finite values")
    epoch = table["epoch"].to_numpy()
    if len(epoch) and (np.any(np.diff(epoch) < 0) or epoch[0] != 0):
        raise InputError(source, "column 'epoch' must start at 0 and never decrease")
    if len(epoch) and np.any(np.diff(np.unique(epoch)) != 1):
        raise InputError(source, "column 'epoch' must be consecutive")
    t = time_seconds(table).to_numpy()
    starts = np.r_[0, np.flatnonzero(np.diff(epoch)) + 1] if len(epoch) else np.array([], int)
    if len(starts) > 1 and np.any(np.diff(t[starts]) <= 0):
        raise InputError(source, "epoch times must increase strictly with 'epoch'")
    if len(table) and table.duplicated(["epoch", "sat"]).any():
        raise InputError(source, "a satellite appears twice in one epoch")
    check_physical_ranges(table, source)


def _norm(xyz: np.ndarray) -> np.ndarray:
    """Row norms of an (N, 3) array without overflow (hypot: finite up to 1e308)."""
    return np.hypot(np.hypot(xyz[:, 0], xyz[:, 1]), xyz[:, 2])


def _check_columns(columns: list[str], source) -> None:
    """The columns must be :data:`COLUMN_NAMES` in order: name what is missing, extra or moved."""
    if columns == list(COLUMN_NAMES):
        return
    missing = [c for c in COLUMN_NAMES if c not in columns]
    extra = [c for c in columns if c not in COLUMN_NAMES]
    if not columns:
        problem = "has no columns"
    elif missing or extra:
        problem = "; ".join(p for p in (missing and f"lacks the column(s) {', '.join(missing)}",
                                        extra and f"has unknown column(s) {', '.join(extra)}") if p)
    else:
        problem = "has its columns out of order"
    raise InputError(source, f"observation table {problem} (expected the {len(COLUMN_NAMES)} "
                             "columns of bcead.obs.COLUMNS, as bcead observations writes)")


def check_physical_ranges(table: pd.DataFrame, source: str | PathLike | None = None) -> None:
    """Raise :class:`InputError` naming the column, the row count and the expected range of the
    first of :data:`PHYSICAL_RANGES` that some (finite) value violates."""
    for check in PHYSICAL_RANGES:
        values = table[list(check.columns)].to_numpy(float)
        values = values[:, 0] if values.shape[1] == 1 else _norm(values)
        bad = np.flatnonzero(np.isfinite(values) & ((values < check.low) | (values > check.high)))
        if bad.size:
            raise InputError(source, f"column {', '.join(check.columns)}: {check.what} outside "
                                     f"[{check.low:g}, {check.high:g}] {check.unit} in {bad.size} "
                                     f"of {len(values)} rows (first: row {bad[0] + 1}, "
                                     f"{values[bad[0]]:g} {check.unit})")


def time_seconds(table: pd.DataFrame) -> pd.Series:
    """Continuous time in seconds: ``week * 604800 + tow``."""
    return table["week"].astype("float64") * SECONDS_PER_WEEK + table["tow"]


def code_correction(table: pd.DataFrame) -> np.ndarray:
    """Modelled non-geometric terms of the code, m: predicted code = range + clock + this."""
    return (-table["sat_clock"] + table["relativity"] + table["code_bias"] + table["iono"]
            + table["tropo"] + table["shapiro"] - table["sat_pco"]).to_numpy()


def phase_correction(table: pd.DataFrame) -> np.ndarray:
    """Modelled non-geometric terms of the phase, m (without the ambiguity)."""
    windup_m = table["windup"] * table["wavelength"] / (2.0 * math.pi)
    return (-table["sat_clock"] + table["relativity"] - table["iono"] + table["tropo"]
            + table["shapiro"] - table["sat_pco"] + windup_m).to_numpy()


_ATTRS_KEY = b"bcead.attrs"


def write_table(table: pd.DataFrame, path: str | PathLike) -> None:
    """Validate and write the table to Parquet atomically (attrs go to the file metadata, the
    odometry as JSON under its own key)."""
    validate(table, path)
    attrs = {k: v for k, v in table.attrs.items() if k != odo.ATTR}
    plain = table.copy(deep=False)
    plain.attrs = attrs                       # pyarrow writes the attrs too, as JSON
    meta = {_ATTRS_KEY.decode(): json.dumps(attrs, sort_keys=True, default=json_default)}
    odometry = odo.of(table)
    if odometry is not None:
        meta[odo.METADATA_KEY.decode()] = odometry.to_json()
    write_parquet(plain, path, metadata=meta)


def read_table(path: str | PathLike) -> pd.DataFrame:
    """Read and validate an observation table written by :func:`write_table`."""
    if Path(path).is_dir():
        raise InputError(path, "is a folder, expected a Parquet observation table "
                               "(bcead observations --out)")
    if not Path(path).exists():
        raise InputError(path, "no such file")
    try:
        arrow = pq.read_table(path)
    except (OSError, pa.ArrowInvalid) as exc:
        raise InputError(path, f"not a readable Parquet observation table ("
                               f"{_arrow_reason(exc)}); expected the output of bcead "
                               "observations") from None
    table = arrow.to_pandas()
    for col in COLUMNS:
        if col.dtype == "str" and col.name in table.columns:
            table[col.name] = table[col.name].astype(object)
    metadata = arrow.schema.metadata or {}
    raw = metadata.get(_ATTRS_KEY)
    table.attrs = json.loads(raw) if raw else {}
    validate(table, path)
    if odo.METADATA_KEY in metadata:
        odo.attach(table, odo.Odometry.from_json(metadata[odo.METADATA_KEY], path))
    return table


def _arrow_reason(exc: Exception) -> str:
    """pyarrow's reason, first sentence only (never the file's raw bytes it may quote)."""
    text = " ".join(str(exc).split())
    if "magic bytes not found" in text or "Parquet magic" in text:
        return "no Parquet magic bytes: not a Parquet file"
    return text.split(". ")[0][:200]
