"""CODE monthly differential code bias (DCB) files, e.g. ``P1C1_12.DCB``, ``P1P2_12.DCB``.

Layout: a title line naming the bias (``... (P1-C1) ...`` or ``P1-P2``), a few header lines, a
``PRN / STATION NAME  VALUE (NS)  RMS (NS)`` line, a ``***`` ruler, then one record per satellite
(``G01   value  rms``) or station (``G    ALGO 40104M001   value  rms``). Values are nanoseconds.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from os import PathLike
from pathlib import Path

import numpy as np

from bcead.errors import InputError
from bcead.files.compressed import open_text

__all__ = ["DcbTable", "read_dcb", "read_dcb_files"]

_KINDS = ("P1-C1", "P1-P2", "P2-C2")
_SAT = re.compile(r"^[GRECJ]\d\d$")


class DcbTable(dict):
    """Satellite code biases, ns, keyed by satellite id (``'G01'``); a :class:`dict`.

    Attributes
    ----------
    kind : str
        ``'P1-C1'``, ``'P1-P2'`` or ``'P2-C2'``.
    receivers : dict
        Station biases, ns, keyed by ``'<system> <station>'``.
    source : str
        The file read.
    """

    def __init__(self, values: dict[str, float], *, kind: str, receivers: dict[str, float],
                 source: str):
        super().__init__(values)
        self.kind = kind
        self.receivers = receivers
        self.source = source


def read_dcb(path: str | PathLike) -> DcbTable:
    """Read a CODE DCB file.

    Parameters
    ----------
    path : str or PathLike

    Returns
    -------
    DcbTable
        Satellite biases in ns (a dict), with ``kind``, ``receivers`` and ``source``.

    Raises
    ------
    InputError
        Unknown bias kind, no records, or a malformed record.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(path, "no such DCB file")
    try:
        with open_text(path) as stream:   # plain or compressed (.Z, .gz, ...)
            lines = stream.read().splitlines()
    except (OSError, EOFError, ValueError) as exc:
        raise InputError(path, f"cannot read the DCB file ({exc})") from None
    if not lines:
        raise InputError(path, "empty file; expected a CODE DCB file")
    kind = _kind(path, lines[0])
    start = next((i for i, line in enumerate(lines) if line.startswith("***")), None)
    if start is None:
        raise InputError(path, "no '***' ruler line before the records; expected a CODE DCB file")
    sats: dict[str, float] = {}
    receivers: dict[str, float] = {}
    for number, line in enumerate(lines[start + 1:], start=start + 2):
        if not line.strip():
            continue
        name, value = _record(path, line, number)
        target = sats if _SAT.match(name) else receivers
        if name in target:
            raise InputError(path, f"'{name}' appears twice", line=number)
        target[name] = value
    if not sats:
        raise InputError(path, "no satellite records")
    return DcbTable(sats, kind=kind, receivers=receivers, source=str(path))


def read_dcb_files(paths: Iterable[str | PathLike]) -> list[DcbTable]:
    """Read CODE DCB files, one per bias kind.

    Raises
    ------
    InputError
        A file is malformed (:func:`read_dcb`), or gives the same kind as an earlier one (only
        one of the two would be used).
    """
    tables: list[DcbTable] = []
    for path in paths:
        table = read_dcb(path)
        first = next((t for t in tables if t.kind == table.kind), None)
        if first is not None:
            raise InputError(path, f"a second {table.kind} DCB file (the first is "
                                   f"{first.source}); expected one file per bias kind")
        tables.append(table)
    return tables


def _kind(path: Path, title: str) -> str:
    compact = title.upper().replace(" ", "")
    for kind in _KINDS:
        if kind in compact or kind.replace("-", "") in compact:
            return kind
    raise InputError(path, f"title line does not name the bias kind; expected one of {_KINDS}",
                     line=1)


def _record(path: Path, line: str, number: int) -> tuple[str, float]:
    head = line[:26]
    sat = head[:3].strip()
    station = head[5:26].strip() if len(head) > 5 else ""
    name = sat if not station else f"{sat} {station}"
    fields = line[26:].split()
    if not name or len(fields) < 2:  # fewer: a record cut off (in its value, say)
        raise InputError(path, "record must be '<PRN or system+station>  <value ns>  <rms ns>'",
                         line=number)
    if not station and not _SAT.match(sat):
        raise InputError(path, f"'{sat}' is not a satellite id like G05, nor a system letter "
                               "followed by a station name", line=number)
    try:
        value = float(fields[0])
    except ValueError:
        raise InputError(path, f"value '{fields[0]}' is not a number", line=number) from None
    if not np.isfinite(value) or abs(value) > 1e4:
        raise InputError(path, f"value {value} ns is not a plausible code bias", line=number)
    return name, value
