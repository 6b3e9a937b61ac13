"""RINEX 2.11 GPS observation writer (C1 L1 D1 S1, LLI on L1, optional SSI), vectorised.

The inverse of :func:`bcead.io.rinex_obs.read_obs` for GPS L1: values are written ``F14.3``
(pseudorange m, phase cycles, Doppler Hz, signal strength dB-Hz) and epochs with 7 decimals of
seconds from integer 100-ns ticks, so a frame whose values lie on those grids comes back
bit-identical. Observation lines are built as one character matrix (no Python loop per row);
a 30-minute 10 Hz drive (1.5e5 rows) takes well under a second.
"""

from __future__ import annotations

from collections.abc import Mapping
from os import PathLike

import numpy as np
import pandas as pd

from bcead.constants import GPS_L1_WAVELENGTH
from bcead.files.atomic import atomic_path
from bcead.files.fixedfmt import blanks, fixed_chars
from bcead.io.gpstime import TICKS_PER_SECOND, civil_from_days, ticks_from_week_tow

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
                     header: Mapping[str, object] | None = None, ssi: bool = False) -> None:
    """Write GPS L1 observations as a RINEX 2.11 observation file, atomically.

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
        after C1 and L1.

    Raises
    ------
    ValueError
        Non-GPS rows, duplicate satellites in an epoch, missing columns, unknown header keys,
        or a value too large for ``F14.3``.
    """
    fields = _header_fields(header)
    rows = _normalise(frame)
    ticks = rows["ticks"].to_numpy()
    starts = np.r_[0, np.flatnonzero(np.diff(ticks)) + 1]
    epoch_ticks = ticks[starts]
    if fields["date"] is None:
        fields["date"] = _calendar(epoch_ticks[:1])[0].strftime("%Y%m%d %H%M%S") + " GPS"
    text = _header_text(fields, epoch_ticks)
    body = _interleave(_epoch_lines(rows, starts), _observation_lines(rows, ssi), starts)
    with atomic_path(path) as tmp:
        tmp.write_bytes(text.encode("ascii") + body)


def _header_fields(header: Mapping[str, object] | None) -> dict[str, object]:
    fields = dict(HEADER_DEFAULTS)
    unknown = sorted(set(header or {}) - set(fields))
    if unknown:
        raise ValueError(f"unknown RINEX header fields {unknown}; expected {sorted(fields)}")
    fields.update(header or {})
    return fields


def _normalise(frame: pd.DataFrame) -> pd.DataFrame:
    missing = [c for c in ("week", "tow", "pseudorange", "phase", "doppler", "snr")
               if c not in frame.columns]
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
    rows = rows.sort_values(["ticks", "prn"], kind="stable").reset_index(drop=True)
    if rows.duplicated(["ticks", "prn"]).any():
        raise ValueError("a satellite appears twice in one epoch")
    if not ((rows["prn"] >= 1) & (rows["prn"] <= 99)).all():
        raise ValueError("PRN must be within 1-99")
    return rows


def _calendar(ticks: np.ndarray) -> list[pd.Timestamp]:
    return [pd.Timestamp("1980-01-06") + pd.Timedelta(int(t) * 100, "ns") for t in ticks]


def _header_text(fields: dict[str, object], epoch_ticks: np.ndarray) -> str:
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
            rec(f"{1:6d}{1:6d}", "WAVELENGTH FACT L1/2"),
            rec(f"{4:6d}" + "".join(f"{t:>6s}" for t in ("C1", "L1", "D1", "S1")),
                "# / TYPES OF OBSERV")]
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


def _observation_lines(rows: pd.DataFrame, ssi: bool) -> np.ndarray:
    n = len(rows)
    lli = rows["lli"].to_numpy().astype(np.int64)
    if np.any((lli < 0) | (lli > 9)):
        raise ValueError("lli must be a digit 0-9")
    lli_chars = np.where(lli > 0, ord("0") + lli, ord(" ")).astype(np.uint8)[:, None]
    if ssi:
        snr = rows["S1"].to_numpy(dtype=float)
        digit = np.clip(np.floor(np.nan_to_num(snr, nan=0.0) / 6.0), 1, 9).astype(np.int64)
        ssi_chars = np.where(np.isfinite(snr), ord("0") + digit, ord(" ")).astype(np.uint8)
    else:
        ssi_chars = np.full(n, ord(" "), dtype=np.uint8)
    ssi_chars = ssi_chars[:, None]
    parts = [fixed_chars(rows["C1"], 3, 14), blanks(n, 1), ssi_chars,
             fixed_chars(rows["L1"], 3, 14), lli_chars, ssi_chars,
             fixed_chars(rows["D1"], 3, 14), blanks(n, 2),
             fixed_chars(rows["S1"], 3, 14), blanks(n, 2),
             np.full((n, 1), ord("\n"), dtype=np.uint8)]
    return np.hstack(parts)


def _interleave(epoch_lines: list[bytes], obs: np.ndarray, starts: np.ndarray) -> bytes:
    bounds = np.r_[starts, len(obs)]
    out = []
    for k, head in enumerate(epoch_lines):
        out.append(head)
        out.append(obs[bounds[k]:bounds[k + 1]].tobytes())
    return b"".join(out)
