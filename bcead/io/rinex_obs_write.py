"""RINEX 2.11 GPS observation writer (C1 L1 D1 S1 by default; P1 P2 L2 on request; LLI on the
phases, optional SSI), vectorised.

The inverse of :func:`bcead.io.rinex_obs.read_obs` (``second_frequency=True`` for P1 P2 L2):
values are written ``F14.3`` (pseudorange m, phase cycles, Doppler Hz, signal strength dB-Hz)
and epochs with 7 decimals of seconds from integer 100-ns ticks, so a frame whose values lie on
those grids comes back bit-identical. More than five types take two lines per satellite, as
RINEX 2 lays them out. Observation lines are built as one character matrix (no Python loop per
row); a 30-minute 10 Hz drive (1.5e5 rows) takes well under a second.
"""

from __future__ import annotations

from collections.abc import Mapping
from os import PathLike

import numpy as np
import pandas as pd

from bcead.constants import C_LIGHT, GPS_L1_WAVELENGTH, GPS_L2_HZ
from bcead.files.atomic import atomic_path
from bcead.files.fixedfmt import blanks, fixed_chars
from bcead.io.gpstime import TICKS_PER_SECOND, civil_from_days, ticks_from_week_tow

GPS_L2_WAVELENGTH = C_LIGHT / GPS_L2_HZ
"""GPS L2 carrier wavelength, m."""
TYPES = ("C1", "L1", "D1", "S1")
"""The observation types written by default."""
COLUMN_OF = {"C1": "pseudorange", "L1": "phase", "D1": "doppler", "S1": "snr",
             "P1": "pseudorange_p1", "P2": "pseudorange_2", "L2": "phase_2"}
"""The frame column of each type that can be written (phases in m, written in cycles)."""

HEADER_DEFAULTS: dict[str, object] = {
    "program": "bcead", "run_by": "", "date": None, "marker_name": "UNKNOWN",
    "marker_number": None, "observer": "", "agency": "", "receiver_number": "",
    "receiver_type": "", "receiver_version": "", "antenna_number": "", "antenna_type": "",
    "approx_position": (0.0, 0.0, 0.0), "antenna_delta": (0.0, 0.0, 0.0), "interval": None,
    "comments": (),
}
"""Header fields of :func:`write_rinex2_obs` and their defaults (``date`` defaults to the first
epoch, so output is deterministic)."""

_TICKS_PER_DAY = 86_400 * TICKS_PER_SECOND


def write_rinex2_obs(frame: pd.DataFrame, path: str | PathLike, *,
                     header: Mapping[str, object] | None = None, ssi: bool = False,
                     types: tuple[str, ...] = TYPES) -> None:
    """Write GPS observations as a RINEX 2.11 observation file, atomically.

    Parameters
    ----------
    frame : pandas.DataFrame
        One row per epoch x satellite with ``week``, ``tow`` (s, GPS), ``prn`` (or ``sat``
        like ``G05``), ``pseudorange`` (m), ``phase`` (m), ``doppler`` (Hz), ``snr`` (dB-Hz);
        optional ``lli`` (int, default 0), ``epoch_flag`` (0/1, default 0), ``system``
        (must be ``G``) and ``wavelength`` (m, default GPS L1). NaN values are left blank.
    path : str or PathLike
        Output file.
    header : mapping, optional
        Header fields, see :data:`HEADER_DEFAULTS` (``approx_position`` ECEF m,
        ``antenna_delta`` H/E/N m, ``interval`` s, ``comments`` list of str).
    ssi : bool, default=False
        Also write the signal-strength digit (``clip(floor(snr / 6), 1, 9)``, the RINEX 3 table)
        after every code and phase.
    types : tuple of str, default ("C1", "L1", "D1", "S1")
        The observation types, in order, of :data:`COLUMN_OF`: ``P1`` (``pseudorange_p1``, m),
        ``P2`` (``pseudorange_2``, m) and ``L2`` (``phase_2``, m, with ``lli_2``; wavelength
        ``wavelength_2``, default GPS L2) need those columns; a file without ``S1`` keeps the
        signal strength only in the SSI digits (with ``ssi``).

    Raises
    ------
    ValueError
        Non-GPS rows, duplicate satellites in an epoch, missing columns, unknown header keys,
        or a value too large for ``F14.3``.
    """
    fields = _header_fields(header)
    unknown = [t for t in types if t not in COLUMN_OF]
    if unknown or len(set(types)) != len(types) or not types:
        raise ValueError(f"types {list(types)}: expected distinct types of {sorted(COLUMN_OF)}")
    rows = _normalise(frame, types)
    ticks = rows["ticks"].to_numpy()
    starts = np.r_[0, np.flatnonzero(np.diff(ticks)) + 1]
    epoch_ticks = ticks[starts]
    if fields["date"] is None:
        fields["date"] = _calendar(epoch_ticks[:1])[0].strftime("%Y%m%d %H%M%S") + " GPS"
    text = _header_text(fields, epoch_ticks, types)
    body = _interleave(_epoch_lines(rows, starts), _observation_lines(rows, ssi, types), starts)
    with atomic_path(path) as tmp:
        tmp.write_bytes(text.encode("ascii") + body)


def _header_fields(header: Mapping[str, object] | None) -> dict[str, object]:
    fields = dict(HEADER_DEFAULTS)
    unknown = sorted(set(header or {}) - set(fields))
    if unknown:
        raise ValueError(f"unknown RINEX header fields {unknown}; expected {sorted(fields)}")
    fields.update(header or {})
    return fields


def _normalise(frame: pd.DataFrame, types: tuple[str, ...]) -> pd.DataFrame:
    needed = ["week", "tow", "pseudorange", "phase", "doppler", "snr",
              *(COLUMN_OF[t] for t in types if t in ("P1", "P2", "L2"))]
    missing = [c for c in needed if c not in frame.columns]
    if "prn" not in frame.columns and "sat" not in frame.columns:
        missing.append("prn or sat")
    if missing:
        raise ValueError(f"frame lacks columns {missing}")
    system = frame["system"].astype(str) if "system" in frame else (
        frame["sat"].astype(str).str[0] if "sat" in frame else pd.Series("G", frame.index))
    if (system != "G").any():
        raise ValueError(f"only GPS rows can be written, found systems {sorted(set(system))}")
    prn = frame["prn"] if "prn" in frame else frame["sat"].astype(str).str[1:].astype(int)
    wavelength = frame.get("wavelength", GPS_L1_WAVELENGTH)
    rows = pd.DataFrame({
        "ticks": ticks_from_week_tow(frame["week"], frame["tow"]), "prn": prn.astype(np.int64),
        "C1": frame["pseudorange"], "L1": frame["phase"] / wavelength,
        "D1": frame["doppler"], "S1": frame["snr"],
        "lli": frame.get("lli", 0),
        "flag": frame.get("epoch_flag", 0)})
    if "P1" in types:
        rows["P1"] = frame["pseudorange_p1"].to_numpy(float)
    if "P2" in types:
        rows["P2"] = frame["pseudorange_2"].to_numpy(float)
    if "L2" in types:
        rows["L2"] = (frame["phase_2"] / frame.get("wavelength_2", GPS_L2_WAVELENGTH)).to_numpy()
        rows["lli_2"] = np.asarray(frame.get("lli_2", 0)) * np.ones(len(frame), np.int64)
    rows = rows.sort_values(["ticks", "prn"], kind="stable").reset_index(drop=True)
    if rows.duplicated(["ticks", "prn"]).any():
        raise ValueError("a satellite appears twice in one epoch")
    if not ((rows["prn"] >= 1) & (rows["prn"] <= 99)).all():
        raise ValueError("PRN must be within 1-99")
    return rows


def _calendar(ticks: np.ndarray) -> list[pd.Timestamp]:
    return [pd.Timestamp("1980-01-06") + pd.Timedelta(int(t) * 100, "ns") for t in ticks]


def _header_text(fields: dict[str, object], epoch_ticks: np.ndarray,
                 types: tuple[str, ...]) -> str:
    def rec(content: str, label: str) -> str:
        return f"{content:60.60s}{label}\n"

    x, y, z = (float(v) for v in fields["approx_position"])
    h, e, n = (float(v) for v in fields["antenna_delta"])
    out = [rec(f"{2.11:9.2f}{'':11s}{'OBSERVATION DATA':20s}{'G (GPS)':20s}",
               "RINEX VERSION / TYPE"),
           rec(f"{fields['program']!s:20.20s}{fields['run_by']!s:20.20s}{fields['date']!s:20.20s}",
               "PGM / RUN BY / DATE")]
    out += [rec(str(c), "COMMENT") for c in fields["comments"]]
    out.append(rec(str(fields["marker_name"]), "MARKER NAME"))
    if fields["marker_number"] is not None:
        out.append(rec(str(fields["marker_number"]), "MARKER NUMBER"))
    out += [rec(f"{fields['observer']!s:20.20s}{fields['agency']!s:40.40s}", "OBSERVER / AGENCY"),
            rec(f"{fields['receiver_number']!s:20.20s}{fields['receiver_type']!s:20.20s}"
                f"{fields['receiver_version']!s:20.20s}", "REC # / TYPE / VERS"),
            rec(f"{fields['antenna_number']!s:20.20s}{fields['antenna_type']!s:20.20s}",
                "ANT # / TYPE"),
            rec(f"{x:14.4f}{y:14.4f}{z:14.4f}", "APPROX POSITION XYZ"),
            rec(f"{h:14.4f}{e:14.4f}{n:14.4f}", "ANTENNA: DELTA H/E/N"),
            rec(f"{1:6d}{1:6d}", "WAVELENGTH FACT L1/2")]
    out += [rec((f"{len(types):6d}" if k == 0 else " " * 6)
                + "".join(f"{t:>6s}" for t in types[k:k + 9]), "# / TYPES OF OBSERV")
            for k in range(0, len(types), 9)]
    if fields["interval"] is not None:
        out.append(rec(f"{float(fields['interval']):10.3f}", "INTERVAL"))
    for ticks, label in ((epoch_ticks[0], "TIME OF FIRST OBS"),
                         (epoch_ticks[-1], "TIME OF LAST OBS")):
        (year,), (month,), (day,) = civil_from_days([ticks // _TICKS_PER_DAY])
        sod = int(ticks % _TICKS_PER_DAY)
        hour, minute = sod // (3600 * TICKS_PER_SECOND), sod // (60 * TICKS_PER_SECOND) % 60
        sec = sod % (60 * TICKS_PER_SECOND)
        out.append(rec(f"{year:6d}{month:6d}{day:6d}{hour:6d}{minute:6d}"
                       f"{sec // TICKS_PER_SECOND:5d}.{sec % TICKS_PER_SECOND:07d}     GPS", label))
    out.append(rec("", "END OF HEADER"))
    return "".join(out)


def _epoch_lines(rows: pd.DataFrame, starts: np.ndarray) -> list[bytes]:
    ticks = rows["ticks"].to_numpy()[starts]
    days = ticks // _TICKS_PER_DAY
    year, month, day = civil_from_days(days)
    sod = ticks - days * _TICKS_PER_DAY
    hour, minute = sod // (3600 * TICKS_PER_SECOND), sod // (60 * TICKS_PER_SECOND) % 60
    sec = sod % (60 * TICKS_PER_SECOND)
    flags = rows["flag"].to_numpy()[starts]
    sats = np.char.add("G", np.char.zfill(rows["prn"].to_numpy().astype(str), 2))
    bounds = np.r_[starts, len(rows)]
    lines = []
    for k in range(len(starts)):
        group = sats[bounds[k]:bounds[k + 1]].tolist()
        head = (f" {year[k] % 100:02d} {month[k]:2d} {day[k]:2d} {hour[k]:2d} {minute[k]:2d}"
                f"{sec[k] // TICKS_PER_SECOND:3d}.{sec[k] % TICKS_PER_SECOND:07d}  "
                f"{flags[k]:1d}{len(group):3d}")
        text = head + "".join(group[:12]) + "\n"
        for j in range(12, len(group), 12):
            text += " " * 32 + "".join(group[j:j + 12]) + "\n"
        lines.append(text.encode("ascii"))
    return lines


def _observation_lines(rows: pd.DataFrame, ssi: bool, types: tuple[str, ...]) -> np.ndarray:
    """One text block per row: the fields of ``types``, five per 80-column line."""
    n = len(rows)
    snr = rows["S1"].to_numpy(dtype=float)
    digit = np.clip(np.floor(np.nan_to_num(snr, nan=0.0) / 6.0), 1, 9).astype(np.int64)
    ssi_chars = (np.where(np.isfinite(snr), ord("0") + digit, ord(" ")).astype(np.uint8)
                 if ssi else np.full(n, ord(" "), dtype=np.uint8))[:, None]
    lli = {kind: _lli_chars(rows[column]) for kind, column in (("L1", "lli"), ("L2", "lli_2"))
           if kind in types}
    parts = []
    for k, kind in enumerate(types):
        indicators = [lli[kind] if kind in lli else blanks(n, 1),
                      ssi_chars if kind[0] in "CPL" else blanks(n, 1)]
        parts += [fixed_chars(rows[kind], 3, 14), *indicators]
        if k % 5 == 4 or k == len(types) - 1:
            parts.append(np.full((n, 1), ord("\n"), dtype=np.uint8))
    return np.hstack(parts)


def _lli_chars(values: pd.Series) -> np.ndarray:
    lli = values.to_numpy().astype(np.int64)
    if np.any((lli < 0) | (lli > 9)):
        raise ValueError("lli must be a digit 0-9")
    return np.where(lli > 0, ord("0") + lli, ord(" ")).astype(np.uint8)[:, None]


def _interleave(epoch_lines: list[bytes], obs: np.ndarray, starts: np.ndarray) -> bytes:
    bounds = np.r_[starts, len(obs)]
    out = []
    for k, head in enumerate(epoch_lines):
        out.append(head)
        out.append(obs[bounds[k]:bounds[k + 1]].tobytes())
    return b"".join(out)
