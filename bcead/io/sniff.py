"""Tell an observation file's format from its content.

:func:`sniff_format` backs ``--format auto``: it decompresses the start of the file if needed
(:mod:`bcead.files.compressed`) and recognises a RINEX header record, libRSF record names
(smartLoc, Chemnitz City, UrbanNav), or a ``.gtsam`` row (``week sow count GPS prn ...``),
whatever the file is called. libRSF's UrbanNav archives hold one ``*Input*`` (sensor data,
:data:`INPUT_MEMBER`) and one ``*GT*`` file (ground truth, :data:`TRUTH_MEMBER`).
"""

from __future__ import annotations

from os import PathLike

from bcead.errors import InputError
from bcead.files.compressed import head_lines

FORMATS = ("rinex", "gtsam", "smartloc")
"""Observation formats known to ``--format``."""
SMARTLOC_RECORDS = ("pseudorange3", "range3", "odom3", "imu", "point3")
"""libRSF record names that mark a file as smartLoc-like (first token of a line)."""
INPUT_MEMBER = "Input"
"""Name hint of the sensor-data member of a libRSF archive (``*_Input.txt``)."""
TRUTH_MEMBER = "GT"
"""Name hint of the ground-truth member of a libRSF archive (``*_GT.txt``)."""


def sniff_format(path: str | PathLike) -> str:
    """Return ``"rinex"``, ``"gtsam"`` or ``"smartloc"`` from the file's content.

    A zip archive of several files is sniffed through its ``*Input*`` member.

    Raises
    ------
    InputError
        The content is none of them (the message says what was seen).
    """
    lines = [ln for ln in head_lines(path, member=INPUT_MEMBER) if ln.strip()]
    if not lines:
        raise InputError(path, "file is empty; cannot tell its format")
    first = lines[0]
    if any(label in first[60:] for label in ("RINEX VERSION / TYPE", "CRINEX VERS")):
        return "rinex"
    tokens = first.split()
    if tokens[0] in SMARTLOC_RECORDS:
        return "smartloc"
    if 20 <= len(tokens) <= 22 and tokens[3] == "GPS" and _numbers(tokens[:3] + tokens[4:]):
        return "gtsam"
    raise InputError(path, f"cannot tell the format from the first line {first[:60]!r}: "
                           "expected a RINEX header record (label in columns 61-80), a smartLoc "
                           f"record {SMARTLOC_RECORDS}, or a .gtsam row 'week sow count GPS prn "
                           "...'", 1)


def resolve_format(path: str | PathLike, fmt: str = "auto") -> str:
    """``fmt`` if it is one of :data:`FORMATS`, the sniffed format for ``"auto"``."""
    if fmt == "auto":
        return sniff_format(path)
    if fmt not in FORMATS:
        raise InputError(None, f"format '{fmt}' is not one of auto, {', '.join(FORMATS)}")
    return fmt


def _numbers(tokens: list[str]) -> bool:
    try:
        [float(t) for t in tokens]
    except ValueError:
        return False
    return True
