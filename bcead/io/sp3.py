"""SP3-a/b/c/d precise orbit and clock files.

Own parser rather than georinex's ``load_sp3``: that one leaves never-written velocity and
clock-rate cells uninitialised, keeps the bad-value marker ``999999.999999`` as a number and
accepts truncated files. Here every missing or bad value is NaN, and a file that disagrees with
its own header (epoch count, satellite list) is rejected.

Units on output: metres, seconds, metres per second; times in continuous GPS seconds
(``week * 604800 + tow``).
"""

from __future__ import annotations

import datetime as dt
from dataclasses import dataclass
from os import PathLike
from pathlib import Path

import numpy as np
from georinex.rio import opener

from bcead.errors import InputError

__all__ = ["BAD_CLOCK", "PreciseOrbitData", "gps_seconds", "parse_sp3_lines", "read_sp3"]

BAD_CLOCK = 999999.0
"""Clock values at or above this (microseconds) are SP3's bad/absent marker 999999.999999."""
GPS_EPOCH = dt.datetime(1980, 1, 6)
_HEADER_TAGS = ("##", "+", "%c", "%f", "%i", "/*")
_MAX_COORDINATE_KM = 1e5
_TIME_SYSTEMS_GPS = {"GPS", "ccc", "", "GAL", "QZS"}  # GST and QZSST are aligned to GPS time


@dataclass(frozen=True)
class PreciseOrbitData:
    """Content of one SP3 file.

    Attributes
    ----------
    sats : tuple of str
        Satellite ids from the header, e.g. ``('G01', 'R02')``.
    t : ndarray (E,)
        Epochs, continuous GPS seconds.
    pos : ndarray (E, S, 3)
        Centre-of-mass ECEF positions, m (NaN where absent).
    clock : ndarray (E, S)
        Clock offsets, s (NaN where absent or bad).
    vel : ndarray (E, S, 3) or None
        Velocities, m/s, when the file has velocity records.
    clock_rate : ndarray (E, S) or None
        Clock rates, s/s, when the file has velocity records.
    version, time_system, coord_system, orbit_type, agency, source : str
        Header facts and the file read.
    """

    sats: tuple[str, ...]
    t: np.ndarray
    pos: np.ndarray
    clock: np.ndarray
    vel: np.ndarray | None
    clock_rate: np.ndarray | None
    version: str
    time_system: str
    coord_system: str
    orbit_type: str
    agency: str
    source: str

    @property
    def interval(self) -> float:
        """Median epoch spacing, s."""
        return float(np.median(np.diff(self.t))) if len(self.t) > 1 else 0.0


def gps_seconds(when: dt.datetime) -> float:
    """Continuous GPS seconds of a calendar date-time given in GPS time."""
    return (when - GPS_EPOCH).total_seconds()


def read_sp3(path: str | PathLike) -> PreciseOrbitData:
    """Read an SP3 file (plain or compressed as georinex's opener supports).

    Parameters
    ----------
    path : str or PathLike
        The SP3 file.

    Raises
    ------
    InputError
        Naming the line and what was expected, for any malformed or inconsistent content.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(path, "no such SP3 file")
    try:
        with opener(path) as f:
            lines = f.read().splitlines()
    except (OSError, UnicodeDecodeError, EOFError, ValueError) as exc:
        raise InputError(path, f"cannot read the SP3 file ({exc})") from None
    return parse_sp3_lines(lines, source=str(path))


def parse_sp3_lines(lines: list[str], source: str = "<sp3>") -> PreciseOrbitData:
    """Parse the lines of an SP3 file; see :func:`read_sp3`."""
    return _Parser(lines, source).parse()


class _Parser:
    def __init__(self, lines: list[str], source: str):
        self.lines = lines
        self.source = source

    def fail(self, message: str, number: int | None = None) -> InputError:
        return InputError(self.source, message, line=number)

    def number(self, text: str, number: int, what: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise self.fail(f"{what} '{text.strip()}' is not a number", number) from None
        if not np.isfinite(value):
            raise self.fail(f"{what} '{text.strip()}' is not finite", number)
        return value

    def parse(self) -> PreciseOrbitData:
        if not self.lines:
            raise self.fail("empty file; expected an SP3 header starting with '#c' or '#d'")
        version, n_epochs, coord, orbit_type, agency = self.first_line(self.lines[0])
        sats, body_start, time_system = self.header()
        index = {s: i for i, s in enumerate(sats)}
        epochs, records = self.body(body_start, index)
        if len(epochs) != n_epochs:
            raise self.fail(f"header declares {n_epochs} epochs but the file holds "
                            f"{len(epochs)} (truncated or inconsistent file)")
        return self.assemble(version, sats, epochs, records, time_system, coord, orbit_type,
                             agency)

    def first_line(self, line: str) -> tuple[str, int, str, str, str]:
        if len(line) < 2 or line[0] != "#" or line[1] not in "abcd":
            raise self.fail("first line must start with '#a', '#b', '#c' or '#d' (SP3)", 1)
        n_epochs = int(self.number(line[32:39], 1, "number of epochs"))
        if n_epochs < 1:
            raise self.fail(f"number of epochs {n_epochs} must be positive", 1)
        return line[1], n_epochs, line[46:51].strip(), line[52:55].strip(), line[56:60].strip()

    def header(self) -> tuple[list[str], int, str]:
        sats: list[str] = []
        declared = None
        time_system = ""
        percent_c_seen = False
        for i, line in enumerate(self.lines[1:], start=2):
            if line.startswith("*"):
                break
            if line.startswith("+ "):
                if declared is None:
                    declared = int(self.number(line[3:6], i, "number of satellites"))
                sats.extend(_sat_ids(line[9:60]))
            elif line.startswith("%c") and not percent_c_seen:
                percent_c_seen = True
                time_system = line[9:12].strip()
            elif not line.startswith(_HEADER_TAGS):
                raise self.fail(f"unexpected line starting '{line[:3]}' in the header; "
                                "expected '##', '+', '++', '%c', '%f', '%i', '/*' or the first "
                                "epoch line", i)
        else:
            raise self.fail("no epoch line ('*  YYYY MM DD ...') after the header")
        if declared is None:
            raise self.fail("no satellite list ('+' lines) in the header", 3)
        sats = [_normalise_sat(s) for s in sats if s.strip() not in ("", "0", "00")]
        if len(sats) != declared:
            raise self.fail(f"header declares {declared} satellites but lists {len(sats)}", 3)
        if len(set(sats)) != len(sats):
            raise self.fail("satellite list in the header has duplicates", 3)
        if time_system not in _TIME_SYSTEMS_GPS:
            raise self.fail(f"time system '{time_system}' is not supported; expected GPS")
        return sats, i - 1, time_system

    def body(self, start: int, index: dict[str, int]
             ) -> tuple[list[float], list[tuple[int, int, str, int]]]:
        epochs: list[float] = []
        records: list[tuple[int, int, str, int]] = []  # (epoch, sat index, kind, line)
        seen: set[tuple[str, int]] = set()
        n_pos = 0
        for number, line in enumerate(self.lines[start:], start=start + 1):
            if not line.strip() or line.startswith(("EP", "EV", "/*")):
                continue
            if line.startswith("EOF"):
                break
            if line.startswith("*"):
                if epochs and n_pos == 0:
                    raise self.fail("previous epoch has no position records", number)
                t = self.epoch_time(line, number)
                if epochs and t <= epochs[-1]:
                    raise self.fail("epochs must increase strictly", number)
                epochs.append(t)
                seen.clear()
                n_pos = 0
            elif line[0] in "PV":
                if not epochs:
                    raise self.fail("record before the first epoch line", number)
                sat = _normalise_sat(line[1:4])
                if sat not in index:
                    raise self.fail(f"satellite '{sat}' is not in the header's list", number)
                if (line[0], index[sat]) in seen:
                    raise self.fail(f"satellite '{sat}' appears twice in one epoch", number)
                seen.add((line[0], index[sat]))
                records.append((len(epochs) - 1, index[sat], line[0], number - 1))
                n_pos += line[0] == "P"
            else:
                raise self.fail(f"unexpected line starting '{line[:3]}'; expected '*', 'P', "
                                "'V', 'EP', 'EV' or 'EOF'", number)
        if epochs and n_pos == 0:
            raise self.fail(f"last epoch has no position records (truncated file?); "
                            f"{len(epochs)} epoch lines read")
        return epochs, records

    def epoch_time(self, line: str, number: int) -> float:
        fields = line[1:].split()
        if len(fields) != 6:
            raise self.fail("epoch line must be '*  YYYY MM DD hh mm ss.ssssssss'", number)
        try:
            year, month, day, hour, minute = (int(x) for x in fields[:5])
            seconds = float(fields[5])
            if not 0.0 <= seconds < 61.0:
                raise ValueError(seconds)
            when = dt.datetime(year, month, day, hour, minute) + dt.timedelta(seconds=seconds)
        except (ValueError, OverflowError):
            raise self.fail(f"bad epoch date-time '{line[1:].strip()}'", number) from None
        return gps_seconds(when)

    def assemble(self, version, sats, epochs, records, time_system, coord, orbit_type, agency
                 ) -> PreciseOrbitData:
        n_e, n_s = len(epochs), len(sats)
        pos = np.full((n_e, n_s, 3), np.nan)
        clock = np.full((n_e, n_s), np.nan)
        has_vel = any(kind == "V" for _, _, kind, _ in records)
        vel = np.full((n_e, n_s, 3), np.nan) if has_vel else None
        rate = np.full((n_e, n_s), np.nan) if has_vel else None
        for e, s, kind, i in records:
            xyz, clk = self.values(self.lines[i], i + 1)
            if kind == "P":
                if np.any(xyz != 0.0):
                    pos[e, s] = xyz * 1e3            # km -> m
                if clk is not None:
                    clock[e, s] = clk * 1e-6         # microseconds -> s
            else:
                if np.any(xyz != 0.0):
                    vel[e, s] = xyz * 0.1            # dm/s -> m/s
                if clk is not None:
                    rate[e, s] = clk * 1e-10         # 1e-4 microseconds/s -> s/s
        return PreciseOrbitData(tuple(sats), np.asarray(epochs), pos, clock, vel, rate, version,
                                time_system or "GPS", coord, orbit_type, agency, self.source)

    def values(self, line: str, number: int) -> tuple[np.ndarray, float | None]:
        if len(line.rstrip()) < 46:
            raise self.fail("record must hold x, y, z (columns 5-46)", number)
        xyz = np.array([self.number(line[4 + 14 * k:18 + 14 * k], number, "coordinate")
                        for k in range(3)])
        if np.any(np.abs(xyz) > _MAX_COORDINATE_KM):
            raise self.fail(f"coordinate beyond {_MAX_COORDINATE_KM:.0f} (km or dm/s)", number)
        clk_text = line[46:60]
        clk = None
        if clk_text.strip() and (len(clk_text) < 14 or clk_text[-1] == " "):
            raise self.fail(f"clock '{clk_text.strip()}' does not end in column 60 (F14.6 in "
                            "columns 47-60): the line is cut off or misaligned", number)
        if clk_text.strip():
            value = self.number(clk_text, number, "clock")
            clk = None if abs(value) >= BAD_CLOCK else value
        return xyz, clk


def _sat_ids(text: str) -> list[str]:
    return [text[i:i + 3] for i in range(0, len(text), 3) if len(text[i:i + 3]) == 3]


def _normalise_sat(raw: str) -> str:
    """``'G01'`` from ``'G01'``, ``'G 1'`` or SP3-a's ``'  1'``."""
    if len(raw) < 3:
        return raw.strip()
    system = raw[0] if raw[0].strip() else "G"
    digits = raw[1:].strip()
    if digits.isascii() and digits.isdigit():
        return f"{system}{int(digits):02d}"
    return raw.strip()
