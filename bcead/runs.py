"""The run files of one estimator on one dataset: a spec and a write / read pair per file.

One module owns the files ``bcead estimate`` and ``bcead evaluate`` write and every reader reads
(as :mod:`bcead.obs` owns the observation table), each in its own plain format:

==============  =====================================  ==========================================
file            written by                             content
==============  =====================================  ==========================================
trajectory      :func:`write_trajectory` (CSV)         :data:`TRAJECTORY`: one row per epoch
solution        :func:`write_pos` (RTKLIB .pos)        the trajectory as RTKLIB writes solutions
diagnostics     :func:`write_diagnostics` (JSON)       settings, layout, per-iteration history
measurements    :func:`write_measurements` (Parquet)   one row per measurement (residuals, ...)
timings         :func:`write_timings` (JSON)           wall time per stage and iteration
errors          :func:`write_errors` (Parquet)         per-epoch errors, the summary as metadata
summary         :func:`write_summary` (JSON)           the run's statistics
==============  =====================================  ==========================================

JSON goes through the one sanitiser (:func:`bcead.files.jsonio.json_ready`), Parquet through
the one writer (:func:`bcead.files.parquet.write_parquet`); the same inputs give the same bytes
(wall times live in the timings file only). A new trajectory column is one :class:`Column` of
:data:`TRAJECTORY`; a new diagnostics field is one key of the document
(:meth:`bcead.core.result.FitResult.diagnostics`).
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from os import PathLike
from pathlib import Path

import numpy as np
import pandas as pd

from bcead.constants import SECONDS_PER_WEEK
from bcead.errors import InputError
from bcead.files.atomic import atomic_path, write_text
from bcead.files.jsonio import json_text
from bcead.files.parquet import read_parquet, write_parquet
from bcead.files.text import check_last_line, read_json, read_text

__all__ = ["DIAGNOSTICS_DIGITS", "MEASUREMENTS", "POS_QUALITY_SINGLE", "TRAJECTORY",
           "TRAJECTORY_COLUMNS", "Column", "pos_text", "read_diagnostics", "read_errors",
           "read_measurements", "read_summary", "read_trajectory", "write_diagnostics",
           "write_errors", "write_measurements", "write_pos", "write_summary", "write_timings",
           "write_trajectory"]


@dataclass(frozen=True)
class Column:
    """A trajectory column: its name, its number format (``format`` spec; ``d`` an integer)
    and its unit."""

    name: str
    format: str
    unit: str = ""


TRAJECTORY = (Column("week", "d"), Column("tow", ".6f", "s"), Column("x", ".4f", "m"),
              Column("y", ".4f", "m"), Column("z", ".4f", "m"), Column("clock", ".4f", "m"),
              Column("lat_deg", ".9f", "deg"), Column("lon_deg", ".9f", "deg"),
              Column("height_m", ".4f", "m"), Column("sd_horizontal_m", ".4f", "m"))
"""The trajectory CSV's columns, in order: GPS week and seconds of week; ECEF position (m) and
receiver clock (m); the same position as WGS-84 latitude, longitude (deg) and ellipsoidal height
(m); the marginal standard deviation of its horizontal position, ``sqrt(var_e + var_n)`` (m; the
run's posterior covariance, :meth:`bcead.core.result.FitResult.solution`)."""
TRAJECTORY_COLUMNS = ("week", "tow", "x", "y", "z")
"""Required columns when reading (``clock`` is optional for evaluation)."""
MEASUREMENTS = {
    "epoch": "epoch index of the table", "week": "GPS week", "tow": "seconds of week [s]",
    "sat": "satellite (system letter and PRN)",
    "code_residual_first": "pseudorange residual h(x) - z of the l2 solve [m]",
    "phase_residual_first": "carrier-phase residual of the l2 solve [m]",
    "code_residual_final": "pseudorange residual of the final solve [m]",
    "phase_residual_final": "carrier-phase residual of the final solve [m]",
    "elevation": "elevation the model used [deg]", "azimuth": "azimuth [deg]",
    "snr": "C/N0 [dB-Hz]", "label_first": "cluster / component of the first robust iteration "
    "(-1 none)", "label_final": "cluster / component of the last robust iteration (-1 none)",
    "code_sigma_apriori": "a-priori pseudorange sigma [m]",
    "phase_sigma_apriori": "a-priori carrier-phase sigma [m]",
    "code_sigma_final": "effective pseudorange sigma of the final solve [m]",
    "phase_sigma_final": "effective carrier-phase sigma of the final solve [m]",
    "code_offset_final": "pseudorange offset (cluster mean) of the final solve [m]",
    "phase_offset_final": "carrier-phase offset of the final solve [m]",
    "weight": "a-priori over final code variance", "downweighted": "final code sigma above "
    "diagnostics.downweight_ratio times the a-priori one",
}
"""The measurements file's columns, in order, with their meaning and unit (one row per
measurement the problem used; ``RobustEstimator.measurements_``)."""
DIAGNOSTICS_DIGITS = 10
"""Significant digits of every float in the JSON diagnostics."""

MAX_RADIUS_M = 1.0e8
"""Largest ECEF distance of an estimate from the Earth's centre, m (beyond every GNSS orbit):
anything farther is a corrupt file, not a position."""

MAX_WEEK = 100_000
"""GPS weeks are counted from 1980 (about 2,400 in 2026); larger values are corrupt."""

_EXPECTED = "a CSV trajectory with the header 'week,tow,x,y,z,clock'"
_HEADER = f"expected {_EXPECTED}"


# --- trajectory ------------------------------------------------------------------------------


def write_trajectory(trajectory: pd.DataFrame, path: str | PathLike) -> None:
    """The trajectory CSV of :data:`TRAJECTORY` (fixed formatting), written atomically, from
    :meth:`bcead.core.result.FitResult.solution`."""
    text = pd.DataFrame({c.name: _formatted(trajectory[c.name], c.format) for c in TRAJECTORY})
    with atomic_path(path) as tmp:
        text.to_csv(tmp, index=False, lineterminator="\n")


def _formatted(values: pd.Series, spec: str) -> list[str] | pd.Series:
    if spec == "d":
        return values.astype(np.int64).astype(str)
    return [f"{v:{spec}}" for v in values]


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
        Earth's centre, times that repeat or go back, no rows.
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
    _check_order(out, path)
    out["week"] = out["week"].astype("int64")
    return out.reset_index(drop=True)


def _check_order(frame: pd.DataFrame, path) -> None:
    """One row per epoch, in strictly increasing time (a repeated row would be scored twice)."""
    t = frame["week"].to_numpy() * SECONDS_PER_WEEK + frame["tow"].to_numpy()
    bad = np.flatnonzero(np.diff(t) <= 0)
    if bad.size:
        i = int(bad[0]) + 1
        what = "repeats" if t[i] == t[i - 1] else "goes back to"
        raise InputError(path, f"time {what} week {frame['week'].iloc[i]:.0f} tow "
                               f"{frame['tow'].iloc[i]:g} s; expected one row per epoch in "
                               "increasing time", line=i + 2)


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


# --- the RTKLIB solution file ---------------------------------------------------------------


POS_QUALITY_SINGLE = 5
"""RTKLIB's ``Q`` of a single-receiver solution without corrections (SOLQ_SINGLE)."""

_POS_HEADER = ("%  {time:<12s} {lat:>14s} {lon:>14s} {h:>10s} {q:>3s} {ns:>3s} {sdn:>8s} {sde:>8s} "
               "{sdu:>8s} {sdne:>8s} {sdeu:>8s} {sdun:>8s} {age:>6s} {ratio:>6s}")
_POS_LEGEND = ("% (lat/lon/height=WGS84/ellipsoidal,Q=1:fix,2:float,3:sbas,4:dgps,5:single,6:ppp,"
               "ns=# of satellites)")


def _signed_sqrt(values: np.ndarray) -> np.ndarray:
    """RTKLIB's ``sqvar``: ``sign(c) sqrt(|c|)`` of a covariance."""
    return np.sign(values) * np.sqrt(np.abs(values))


def pos_text(solution: pd.DataFrame, *, comments: tuple[str, ...] = ()) -> str:
    """The ``.pos`` text of a solution: RTKLIB's solution format, as its ``outsol`` writes
    it, so that rtkplot, RTKLIB's ``readsol`` and the tools built on it read bcead's runs.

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

    Parameters
    ----------
    solution : DataFrame
        Per epoch (:meth:`bcead.core.result.FitResult.solution`): ``week``, ``tow`` (s),
        ``lat_deg``, ``lon_deg``, ``height_m``, ``ns``; optional ``cov_ee cov_nn cov_uu cov_en
        cov_eu cov_nu`` (m^2; 0 where absent or NaN).
    comments : tuple of str
        Header lines (program, inputs, estimator...), each written after ``% ``.
    """
    n = len(solution)

    def column(name: str) -> np.ndarray:
        return (solution[name].to_numpy(float) if name in solution.columns else np.zeros(n))

    cov = {k: np.nan_to_num(column(f"cov_{k}")) for k in ("nn", "ee", "uu", "en", "eu", "nu")}
    sd = [np.sqrt(np.maximum(cov[k], 0.0)) for k in ("nn", "ee", "uu")]
    sq = [_signed_sqrt(cov[k]) for k in ("en", "eu", "nu")]
    week = solution["week"].to_numpy(np.int64)
    tow = solution["tow"].to_numpy(float)
    lat, lon, h = (solution[c].to_numpy(float) for c in ("lat_deg", "lon_deg", "height_m"))
    ns = solution["ns"].to_numpy(np.int64)
    lines = [f"% {c}" for c in comments] + [_POS_LEGEND, _POS_HEADER.format(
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


# --- diagnostics, timings, measurements ------------------------------------------------------


def write_diagnostics(path: str | PathLike, doc: dict) -> None:
    """The diagnostics document (:meth:`~bcead.core.result.FitResult.diagnostics`) as JSON,
    floats to :data:`DIAGNOSTICS_DIGITS` significant digits."""
    write_text(path, json_text(doc, indent=1, significant=DIAGNOSTICS_DIGITS))


def read_diagnostics(path: str | PathLike) -> dict:
    """The diagnostics of ``bcead estimate`` (JSON)."""
    doc = read_json(path, "the diagnostics of bcead estimate (JSON)")
    if not isinstance(doc, dict) or "history" not in doc:
        raise InputError(path, "not the diagnostics of bcead estimate (no 'history')")
    return doc


def write_timings(path: str | PathLike, doc: dict) -> None:
    """Wall times per stage and iteration (:meth:`~bcead.core.result.FitResult.timings`)."""
    write_text(path, json_text(doc, indent=1))


def write_measurements(measurements: pd.DataFrame, path: str | PathLike) -> None:
    """Parquet of the per-measurement results, the :data:`MEASUREMENTS` columns in order (no
    pandas metadata: the bytes are the data's)."""
    if tuple(measurements.columns) != tuple(MEASUREMENTS):
        raise ValueError(f"measurements must have the columns {list(MEASUREMENTS)}")
    write_parquet(measurements, path, pandas_metadata=False)


def read_measurements(path: str | PathLike, columns: tuple[str, ...]) -> pd.DataFrame:
    """Per-measurement results of ``bcead estimate`` with at least ``columns``."""
    return read_parquet(path, columns, "per-measurement results")


# --- errors and summary ----------------------------------------------------------------------


def write_errors(errors: pd.DataFrame, path: str | PathLike, summary: dict) -> None:
    """The per-epoch error table, the run summary in its metadata (``bcead.summary``)."""
    write_parquet(errors, path, metadata={"bcead.summary": json_text(summary, indent=None, end="")})


def read_errors(path: str | PathLike, columns: tuple[str, ...]) -> pd.DataFrame:
    """Per-epoch errors of ``bcead evaluate`` with at least ``columns``."""
    return read_parquet(path, columns, "per-epoch errors")


def write_summary(path: str | PathLike, summary: dict) -> None:
    """The run summary of ``bcead evaluate`` as JSON."""
    write_text(path, json_text(summary, indent=2))


def read_summary(path: str | PathLike) -> dict:
    """A run summary written by ``bcead evaluate``."""
    data = read_json(path, "a run summary of bcead evaluate (JSON)")
    if not isinstance(data, dict) or "median" not in data:
        raise InputError(path, "not a run summary of bcead evaluate (no 'median')")
    return data
