"""Header of a RINEX 2.x / 3.x observation file: validation and the fields the reader needs.

Only what georinex does not check or does not return is parsed here: the version and file type,
observation types per system (and their counts), the time system, GLONASS frequency channels,
RINEX 3 scale factors, RINEX 2 L1 wavelength factors, and the provenance attributes.
"""

from __future__ import annotations

import logging
import re
from dataclasses import dataclass, field
from os import PathLike

from bcead.errors import InputError
from bcead.io.gpstime import GPS_TIME_SYSTEMS

log = logging.getLogger(__name__)

SYSTEMS = "GRESJCI"
"""RINEX satellite system letters (GPS, GLONASS, Galileo, SBAS, QZSS, BeiDou, NavIC)."""
_DEFAULT_TIME_SYSTEM = {"G": "GPS", "R": "GLO", "E": "GAL", "J": "QZS", "C": "BDT", "I": "IRN",
                        "S": "GPS"}
_TIME_SYSTEMS = GPS_TIME_SYSTEMS | {"GLO", "BDT"}
_GLONASS_SLOT = re.compile(r"R\s?(\d{1,2})\s*([+-]?\s?\d{1,2})")


@dataclass
class ObsHeader:
    """What the reader needs from a RINEX observation header.

    Attributes
    ----------
    version : float
        RINEX version, 2.xx or 3.xx.
    major : int
        2 or 3.
    system : str
        File system letter (``M`` for mixed).
    obs_types : dict[str, list[str]]
        Observation types per system letter (RINEX 2: the same list under every letter).
    time_system : str
        GPS, GLO, GAL, BDT, QZS or IRN.
    n_lines : int
        Number of header lines, END OF HEADER included.
    """

    version: float
    major: int
    system: str
    obs_types: dict[str, list[str]]
    time_system: str
    n_lines: int
    approx_position: list[float] | None = None
    interval: float | None = None
    receiver: str = ""
    leap_seconds: int | None = None
    glonass_channel: dict[int, int] = field(default_factory=dict)
    scale_factor: dict[tuple[str, str], int] = field(default_factory=dict)
    l1_half_cycle: set[str] = field(default_factory=set)
    l2_half_cycle: set[str] = field(default_factory=set)

    def types_for(self, system: str) -> list[str]:
        """Observation types of one system ([] if the system is not declared)."""
        return self.obs_types.get(system, [])


def parse_header(lines: list[str], path: str | PathLike) -> ObsHeader:
    """Validate and parse the header at the top of ``lines`` (no line ends).

    Raises
    ------
    InputError
        Empty file, no RINEX VERSION / TYPE first line, unknown version, not an observation
        file, missing END OF HEADER, missing or miscounted observation types, bad numbers.
    """
    if not any(ln.strip() for ln in lines):
        raise InputError(path, "file is empty; expected a RINEX observation header")
    first = lines[0]
    if "RINEX VERSION / TYPE" not in first[60:]:
        raise InputError(path, "first line must be the 'RINEX VERSION / TYPE' header record "
                               f"(label in columns 61-80), found {first[:80]!r}", 1)
    try:
        version = float(first[:9])
    except ValueError:
        raise InputError(path, f"RINEX version {first[:9].strip()!r} is not a number", 1) from None
    if int(version) not in (2, 3):
        raise InputError(path, f"unsupported RINEX version {version:.2f}; expected 2.xx or 3.xx", 1)
    if first[20:21] != "O":
        raise InputError(path, f"file type {first[20:21]!r} (column 21) is not 'O'; this is not "
                               "a RINEX observation file", 1)
    major = int(version)
    system = first[40:41].strip() or "G"
    end = next((i for i, ln in enumerate(lines) if "END OF HEADER" in ln), None)
    if end is None:
        raise InputError(path, "no 'END OF HEADER' line; the header must end with it")
    header = ObsHeader(version, major, system, {}, "GPS", end + 1)
    reader = _Rinex2Types() if major == 2 else _Rinex3Types()
    first_obs = ""
    for number, ln in enumerate(lines[1:end], start=2):
        label, body = ln[60:].strip(), ln[:60]
        try:
            if reader.accepts(label):
                reader.add(body, label)
            elif label == "TIME OF FIRST OBS":
                first_obs = body
            else:
                _parse_optional(header, label, body)
        except (ValueError, IndexError) as exc:
            raise InputError(path, f"malformed '{label}' header record: {exc}", number) from None
    header.obs_types = reader.result(path)
    header.time_system = _time_system(first_obs, system, path)
    return header


def _parse_optional(header: ObsHeader, label: str, body: str) -> None:
    if label == "APPROX POSITION XYZ":
        # split, not fixed columns: real files misalign these F14.4 fields
        header.approx_position = [float(v) for v in body.split()[:3]]
        if len(header.approx_position) != 3:
            raise ValueError("expected three coordinates")
    elif label == "INTERVAL":
        header.interval = float(body[:10])
    elif label == "REC # / TYPE / VERS":
        header.receiver = body[20:40].strip()
    elif label == "LEAP SECONDS" and header.leap_seconds is None:
        header.leap_seconds = int(body[:6])
    elif label == "GLONASS SLOT / FRQ #":
        for slot, channel in _GLONASS_SLOT.findall(body[4:]):
            header.glonass_channel[int(slot)] = int(channel.replace(" ", ""))
    elif label == "SYS / SCALE FACTOR":
        _scale_factor(header, body)
    elif label == "WAVELENGTH FACT L1/2":
        _wavelength_factor(header, body)


def _scale_factor(header: ObsHeader, body: str) -> None:
    system, factor = body[0], int(body[2:6])
    types = body[10:60].split()
    if factor not in (1, 10, 100, 1000):
        raise ValueError(f"scale factor {factor} is not 1, 10, 100 or 1000")
    for code in types or ["*"]:
        header.scale_factor[(system, code)] = factor


def _wavelength_factor(header: ObsHeader, body: str) -> None:
    l1 = int(body[:6])
    l2 = int(body[6:12].strip() or 0)
    count = int(body[12:18].strip() or 0)
    sats = [body[21 + 6 * k:24 + 6 * k].replace(" ", "0") for k in range(count)]
    if l1 == 2:
        header.l1_half_cycle.update(sats or ["*"])
    if l2 == 2:
        header.l2_half_cycle.update(sats or ["*"])
    elif sats and l2 == 1:
        header.l2_half_cycle.difference_update(sats)


def _time_system(first_obs: str, system: str, path: str | PathLike) -> str:
    tokens = first_obs.split()  # 5 integers and the seconds, then the time system (A3)
    code = tokens[6] if len(tokens) > 6 else ""
    if code:
        if code not in _TIME_SYSTEMS:
            raise InputError(path, f"time system '{code}' in TIME OF FIRST OBS is not one of "
                                   f"{sorted(_TIME_SYSTEMS)}")
        return code
    if system in _DEFAULT_TIME_SYSTEM:
        return _DEFAULT_TIME_SYSTEM[system]
    log.warning("%s: mixed file without a time system in TIME OF FIRST OBS; assuming GPS", path)
    return "GPS"


class _Rinex2Types:
    """Collects ``# / TYPES OF OBSERV`` records (count on the first line, 9 types per line)."""

    def __init__(self):
        self.count: int | None = None
        self.types: list[str] = []

    @staticmethod
    def accepts(label: str) -> bool:
        return label == "# / TYPES OF OBSERV"

    def add(self, body: str, label: str) -> None:
        if self.count is None:
            self.count = int(body[:6])
        self.types += body[6:60].split()

    def result(self, path: str | PathLike) -> dict[str, list[str]]:
        if self.count is None:
            raise InputError(path, "no '# / TYPES OF OBSERV' header record")
        if self.count != len(self.types) or self.count == 0:
            raise InputError(path, f"'# / TYPES OF OBSERV' declares {self.count} types but "
                                   f"lists {len(self.types)}: {self.types}")
        bad = [t for t in self.types if len(t) != 2 or not t[0].isalpha()]
        if bad:
            raise InputError(path, f"observation types {bad} are not RINEX 2 codes like C1, L1")
        return {s: list(self.types) for s in SYSTEMS}


class _Rinex3Types:
    """Collects ``SYS / # / OBS TYPES`` records (13 types per line, continuation lines)."""

    def __init__(self):
        self.types: dict[str, list[str]] = {}
        self.count: dict[str, int] = {}
        self.current = ""

    @staticmethod
    def accepts(label: str) -> bool:
        return label == "SYS / # / OBS TYPES"

    def add(self, body: str, label: str) -> None:
        if body[0] != " ":
            self.current = body[0]
            if self.current not in SYSTEMS:
                raise ValueError(f"unknown satellite system '{self.current}'")
            self.count[self.current] = int(body[3:6])
            self.types[self.current] = []
        elif not self.current:
            raise ValueError("continuation line before the first system")
        self.types[self.current] += body[7:60].split()

    def result(self, path: str | PathLike) -> dict[str, list[str]]:
        if not self.types:
            raise InputError(path, "no 'SYS / # / OBS TYPES' header record")
        for system, types in self.types.items():
            if len(types) != self.count[system] or not types:
                raise InputError(path, f"'SYS / # / OBS TYPES' of system {system} declares "
                                       f"{self.count[system]} types but lists {len(types)}")
            bad = [t for t in types if len(t) != 3 or not t[0].isalpha()]
            if bad:
                raise InputError(path, f"observation types {bad} of system {system} are not "
                                       "RINEX 3 codes like C1C, L1C")
        return self.types

