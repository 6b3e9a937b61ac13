"""RINEX 2/3 GPS navigation files (broadcast ephemerides) through georinex.

:func:`read_nav` returns a :class:`BroadcastNav`: the georinex dataset of GPS records plus what
the header says about the ionosphere (Klobuchar alpha/beta) and the leap seconds. The header is
parsed here because georinex keeps only part of it.

Examples
--------
The drives' day of the WVU release (``shared_data/brdc.18n``)::

    nav = read_nav("brdc.18n")
    nav.ion_alpha    # array([ 8.382e-09, -1.490e-08, -5.960e-08,  1.192e-07])
"""

from __future__ import annotations

import io
import logging
import warnings
from dataclasses import dataclass
from datetime import datetime
from os import PathLike
from pathlib import Path

import georinex
import numpy as np
import xarray
from georinex.rio import opener

from bcead.constants import SECONDS_PER_WEEK
from bcead.errors import InputError

log = logging.getLogger(__name__)

__all__ = ["BroadcastNav", "read_nav"]

_REQUIRED = ("SVclockBias", "SVclockDrift", "SVclockDriftRate", "Crs", "DeltaN", "M0", "Cuc",
             "Eccentricity", "Cus", "sqrtA", "Toe", "Cic", "Omega0", "Cis", "Io", "Crc", "omega",
             "OmegaDot", "IDOT", "health", "TGD")
_MAX_HEADER_LINES = 500
_LINES_V3 = {"G": 8, "E": 8, "J": 8, "C": 8, "I": 8, "R": 4, "S": 4}


@dataclass(frozen=True)
class BroadcastNav:
    """GPS broadcast ephemerides of one navigation file.

    Attributes
    ----------
    dataset : xarray.Dataset
        georinex dataset, dimensions ``(time, sv)``; ``time`` is the time of clock (GPS time),
        variables as named by georinex (``sqrtA``, ``Toe``, ``TGD``, ...); GPS satellites only.
    ion_alpha, ion_beta : ndarray (4,) or None
        Klobuchar coefficients (s, s/semicircle^n and s, s/semicircle^n), None when absent.
    leap_seconds : int or None
        GPS - UTC in seconds from the header, None when absent.
    source : str
        The file read.
    """

    dataset: xarray.Dataset
    ion_alpha: np.ndarray | None
    ion_beta: np.ndarray | None
    leap_seconds: int | None
    source: str

    @property
    def satellites(self) -> list[str]:
        """Satellite ids that have at least one record, e.g. ``['G01', 'G02']``."""
        sqrt_a = self.dataset["sqrtA"].to_numpy()
        return [str(s) for s, ok in zip(self.dataset["sv"].to_numpy(),
                                        np.isfinite(sqrt_a).any(axis=0), strict=True) if ok]


def read_nav(path: str | PathLike) -> BroadcastNav:
    """Read a RINEX 2 or 3 navigation file and keep its GPS ephemerides.

    The record structure is checked here (georinex skips lines it cannot read and drops every
    record of a satellite that has two records with one time of clock); repeated records are
    dropped with a warning, keeping the first.

    Parameters
    ----------
    path : str or PathLike
        RINEX navigation file (plain or compressed as georinex supports).

    Returns
    -------
    BroadcastNav

    Raises
    ------
    InputError
        When the file is not a navigation file, holds no GPS ephemeris, or a record is malformed
        (naming the line).
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(path, "no such navigation file")
    lines, ended = _read_lines(path)
    header, body = _read_header(path, lines)
    alpha, beta = _klobuchar(path, header)
    leap = _leap_seconds(path, header)
    version = float(lines[0][:9])
    if not ended and len(lines) > body:
        _check_last_line(path, lines[-1], len(lines), 3 if version < 3 else 4)
    records = _gps_records(path, lines, body, version)
    dataset = _load_dataset(path, "".join(lines[:body]) + "".join(records))
    _check_records(path, dataset)
    return BroadcastNav(dataset, alpha, beta, leap, str(path))


def _read_lines(path: Path) -> tuple[list[str], bool]:
    """The file's lines, each with a line end, and whether the last one had it."""
    try:
        with opener(path) as f:
            lines = f.read().splitlines(keepends=True)
    except (OSError, UnicodeDecodeError, EOFError, ValueError) as exc:
        raise InputError(path, f"cannot read the navigation file ({exc})") from None
    if not lines:
        raise InputError(path, "empty file; expected a RINEX navigation file")
    ended = lines[-1].endswith("\n")
    return [line if line.endswith("\n") else line + "\n" for line in lines], ended


def _check_last_line(path: Path, line: str, number: int, first_col: int) -> None:
    """A last line without line end must end with a whole D19.12 field (else it was cut)."""
    text = line.rstrip()
    if text and (len(text) - first_col) % 19:
        raise InputError(path, "the last line has no line end and stops inside one of its "
                               f"19-column D19.12 fields (from column {first_col + 1}): the file "
                               "looks cut off", line=number)


def _read_header(path: Path, lines: list[str]) -> tuple[list[tuple[str, str]], int]:
    """Header lines as ``(label, content)`` pairs, and the index of the first body line."""
    _check_first_line(path, lines[0])
    header: list[tuple[str, str]] = []
    for number, line in enumerate(lines[:_MAX_HEADER_LINES], start=1):
        label, content = line[60:].strip(), line[:60]
        if label == "END OF HEADER":
            return header, number
        header.append((label, content))
    raise InputError(path, "no 'END OF HEADER' line: not a RINEX navigation file")


def _gps_records(path: Path, lines: list[str], start: int, version: float) -> list[str]:
    """The GPS records' lines, validated, duplicates (same satellite and toc) removed."""
    first_col = 3 if version < 3 else 4
    kept: list[str] = []
    seen: set[tuple[str, str]] = set()
    duplicates = 0
    i = start
    while i < len(lines):
        line = lines[i]
        if not line.strip():
            i += 1
            continue
        sat, stamp, size = _record_start(path, line, i + 1, version)
        block = lines[i:i + size]
        if len(block) < size:
            raise InputError(path, f"record of {sat} has {len(block)} of {size} lines "
                                   "(truncated file?)", line=i + 1)
        for k, cont in enumerate(block[1:], start=i + 2):
            _check_fields(path, cont, k, first_col)
        if sat.startswith("G"):
            if (sat, stamp) in seen:
                duplicates += 1
            else:
                seen.add((sat, stamp))
                kept.extend(block)
        i += size
    if duplicates:
        log.warning("%s: %d repeated GPS records (same satellite and time of clock) dropped",
                    path, duplicates)
    return kept


def _record_start(path: Path, line: str, number: int, version: float) -> tuple[str, str, int]:
    if version < 3:
        prn, stamp, size, system = line[:2], line[3:22], 8, "G"
    else:
        system, prn, stamp = line[0], line[1:3], line[4:23]
        size = _LINES_V3.get(system)
        if size is None:
            raise InputError(path, f"record starts with system '{system}'; expected one of "
                                   f"{''.join(_LINES_V3)}", line=number)
    fields = stamp.split()
    ok = prn.strip().isdigit() and len(fields) == 6
    if ok:
        try:
            year, month, day, hour, minute = (int(f) for f in fields[:5])
            seconds = float(fields[5])
            datetime(year if year > 99 else 2000 + year, month, day, hour, minute)
            ok = 0.0 <= seconds < 61.0
        except ValueError:
            ok = False
    if not ok:
        raise InputError(path, "record must start with the satellite number and the time of "
                               f"clock 'yy mm dd hh mm ss.s'; got '{line.rstrip()[:23]}'",
                         line=number)
    return f"{system}{int(prn):02d}", " ".join(fields), size


def _check_fields(path: Path, line: str, number: int, first_col: int) -> None:
    text = line.rstrip("\n")
    for k in range(4):
        field = text[first_col + 19 * k:first_col + 19 * (k + 1)]
        if not field.strip():
            continue
        try:
            float(field.replace("D", "E").replace("d", "e"))
        except ValueError:
            raise InputError(path, f"field {k + 1} '{field.strip()}' is not a number",
                             line=number) from None


def _check_first_line(path: Path, line: str) -> None:
    if "RINEX VERSION / TYPE" not in line:
        raise InputError(path, "first line lacks 'RINEX VERSION / TYPE'; expected a RINEX "
                               "navigation file", line=1)
    try:
        version = float(line[:9])
    except ValueError:
        raise InputError(path, f"RINEX version '{line[:9].strip()}' is not a number",
                         line=1) from None
    kind = line[20]
    if version < 3 and kind != "N":
        raise InputError(path, f"RINEX {version} file type '{kind}' is not GPS navigation "
                               "('N' expected)", line=1)
    if version >= 3 and kind != "N":
        raise InputError(path, f"RINEX {version} file type '{kind}' is not navigation "
                               "('N' expected)", line=1)


def _load_dataset(path: Path, text: str) -> xarray.Dataset:
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FutureWarning)
            dataset = georinex.load(io.StringIO(text), use={"G"})
    except InputError:
        raise
    except Exception as exc:  # georinex raises many types on malformed input
        raise InputError(path, f"georinex could not parse the navigation records "
                               f"({type(exc).__name__}: {exc})") from None
    if dataset is None or "sv" not in dataset.dims or "sqrtA" not in dataset:
        raise InputError(path, "no GPS ephemeris records (only GPS navigation is supported)")
    gps = [str(s).startswith("G") for s in dataset["sv"].to_numpy()]
    dataset = dataset.isel(sv=np.flatnonzero(gps))
    if dataset.sizes.get("sv", 0) == 0 or dataset.sizes.get("time", 0) == 0:
        raise InputError(path, "no GPS ephemeris records (only GPS navigation is supported)")
    return dataset


def _check_records(path: Path, dataset: xarray.Dataset) -> None:
    """Reject records with missing or physically impossible orbit elements."""
    missing = [name for name in _REQUIRED if name not in dataset]
    if missing:
        raise InputError(path, f"navigation records lack the fields {missing}")
    sqrt_a = dataset["sqrtA"].to_numpy()
    present = np.isfinite(sqrt_a)
    if not present.any():
        raise InputError(path, "no complete GPS ephemeris record")
    checks = {
        "sqrtA": (4000.0, 6000.0),        # sqrt(m): GPS semi-major axis about 26,560 km
        "Eccentricity": (0.0, 0.5),
        "Toe": (0.0, SECONDS_PER_WEEK),
    }
    for name, (low, high) in checks.items():
        values = dataset[name].to_numpy()
        bad = present & ~((values >= low) & (values <= high))
        if bad.any():
            t_idx, s_idx = np.argwhere(bad)[0]
            sv = str(dataset["sv"].to_numpy()[s_idx])
            when = np.datetime_as_string(dataset["time"].to_numpy()[t_idx], unit="s")
            raise InputError(path, f"record of {sv} at {when}: {name} = {values[t_idx, s_idx]} "
                                   f"outside [{low}, {high}]")
    for name in _REQUIRED:
        values = dataset[name].to_numpy()
        if name in ("TGD", "health"):
            continue  # some writers leave them blank; treated as 0 / healthy later
        bad = present & ~np.isfinite(values)
        if bad.any():
            t_idx, s_idx = np.argwhere(bad)[0]
            sv = str(dataset["sv"].to_numpy()[s_idx])
            raise InputError(path, f"record of {sv} at index {t_idx}: field {name} is missing")


def _klobuchar(path: Path, header: list[tuple[str, str]]
               ) -> tuple[np.ndarray | None, np.ndarray | None]:
    alpha = beta = None
    for label, content in header:
        if label == "ION ALPHA":
            alpha = _floats(path, content[2:50], 4, label)
        elif label == "ION BETA":
            beta = _floats(path, content[2:50], 4, label)
        elif label == "IONOSPHERIC CORR" and content[:4] == "GPSA":
            alpha = _floats(path, content[5:53], 4, "IONOSPHERIC CORR GPSA")
        elif label == "IONOSPHERIC CORR" and content[:4] == "GPSB":
            beta = _floats(path, content[5:53], 4, "IONOSPHERIC CORR GPSB")
    if (alpha is None) != (beta is None):
        log.warning("%s: only one of the Klobuchar alpha/beta lines is present; ignoring it", path)
        return None, None
    return alpha, beta


def _floats(path: Path, text: str, count: int, label: str) -> np.ndarray:
    fields = [text[i * 12:(i + 1) * 12] for i in range(count)]
    try:
        return np.array([float(f.replace("D", "E").replace("d", "e")) for f in fields])
    except ValueError:
        raise InputError(path, f"header line '{label}' must hold {count} numbers, got "
                               f"'{text.strip()}'") from None


def _leap_seconds(path: Path, header: list[tuple[str, str]]) -> int | None:
    for label, content in header:
        if label == "LEAP SECONDS":
            try:
                return int(content[:6])
            except ValueError:
                raise InputError(path, f"LEAP SECONDS '{content[:6].strip()}' is not an "
                                       "integer") from None
    return None
