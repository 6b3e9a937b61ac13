"""Tell an observation file's format from its content, and open compressed text files.

:func:`sniff_format` backs ``--format auto``: it decompresses the start of the file if needed
and recognises a RINEX header record, libRSF record names (smartLoc, Chemnitz City, UrbanNav), or
a ``.gtsam`` row (``week sow count GPS prn ...``), whatever the file is called.

A zip archive holding one file is read as that file. One holding several is read through the
member whose file name contains a hint (:func:`zip_member`): libRSF's UrbanNav archives hold one
``*Input*`` (sensor data, :data:`INPUT_MEMBER`) and one ``*GT*`` file (ground truth,
:data:`TRUTH_MEMBER`), so the same archive serves as observation file and as reference.
"""

from __future__ import annotations

import bz2
import contextlib
import gzip
import io
import lzma
import zipfile
from collections.abc import Iterator
from os import PathLike
from pathlib import Path
from typing import IO, TextIO

from bcead.errors import InputError

FORMATS = ("rinex", "gtsam", "smartloc")
"""Observation formats known to ``--format``."""
SMARTLOC_RECORDS = ("pseudorange3", "range3", "odom3", "imu", "point3")
"""libRSF record names that mark a file as smartLoc-like (first token of a line)."""
INPUT_MEMBER = "Input"
"""Name hint of the sensor-data member of a libRSF archive (``*_Input.txt``)."""
TRUTH_MEMBER = "GT"
"""Name hint of the ground-truth member of a libRSF archive (``*_GT.txt``)."""

_MAGIC = ((b"\x1f\x8b", "gzip"), (b"BZh", "bz2"), (b"PK\x03\x04", "zip"),
          (b"\xfd7zXZ\x00", "xz"), (b"\x1f\x9d", "Z"))
_PEEK_LINES = 60


def compression_of(path: str | PathLike) -> str | None:
    """``gzip``, ``bz2``, ``zip``, ``xz`` or ``Z`` from the file's magic bytes, else None."""
    with Path(path).open("rb") as stream:
        magic = stream.read(6)
    return next((kind for prefix, kind in _MAGIC if magic.startswith(prefix)), None)


def zip_files(archive: zipfile.ZipFile) -> list[str]:
    """The archive's file members, without folders and macOS metadata (``__MACOSX/``, ``._*``)."""
    return [name for name in archive.namelist() if not name.endswith("/")
            and not name.startswith("__MACOSX/") and not Path(name).name.startswith("._")]


def zip_member(path: str | PathLike, hint: str | None = None) -> str:
    """The member of the zip archive ``path`` to read.

    Parameters
    ----------
    path : str or PathLike
        A zip archive.
    hint : str, optional
        Text the member's file name must contain (case-sensitive) when the archive holds several
        files, e.g. :data:`INPUT_MEMBER` or :data:`TRUTH_MEMBER`.

    Raises
    ------
    InputError
        The archive holds no file, or several and not exactly one whose name contains ``hint``;
        the message lists the members.
    """
    try:
        with zipfile.ZipFile(path) as archive:
            names = zip_files(archive)
    except (OSError, zipfile.BadZipFile) as exc:
        raise InputError(path, f"cannot read the zip archive ({exc})") from None
    if len(names) == 1:
        return names[0]
    if not names:
        raise InputError(path, "zip archive holds no file")
    if hint is None:
        raise InputError(path, f"zip archive holds {len(names)} files {names}, expected one")
    found = [name for name in names if hint in Path(name).name]
    if len(found) != 1:
        raise InputError(path, f"zip archive holds {len(found)} files whose name contains "
                               f"{hint!r} among its members {names}; expected exactly one")
    return found[0]


@contextlib.contextmanager
def open_member(path: str | PathLike, hint: str | None = None) -> Iterator[IO[bytes]]:
    """Open the member :func:`zip_member` chooses in the zip archive ``path`` (binary)."""
    name = zip_member(path, hint)
    with zipfile.ZipFile(path) as archive, archive.open(name) as raw:
        yield raw


@contextlib.contextmanager
def open_text(path: str | PathLike, member: str | None = None) -> Iterator[TextIO]:
    """Open a plain or gzip/bz2/zip/xz-compressed text file for reading (ASCII, lenient).

    ``member`` is the name hint of :func:`zip_member` for zip archives of several files.
    """
    kind = compression_of(path)
    if kind == "Z":
        from ncompress import decompress

        with io.StringIO(decompress(Path(path).read_bytes()).decode("ascii", "replace")) as s:
            yield s
        return
    if kind == "zip":
        with open_member(path, member) as raw:
            yield io.TextIOWrapper(raw, encoding="ascii", errors="replace")
        return
    openers = {"gzip": gzip.open, "bz2": bz2.open, "xz": lzma.open}
    opener = openers.get(kind or "")
    with (opener(path, "rt", encoding="ascii", errors="replace") if opener
          else open(path, encoding="ascii", errors="replace")) as stream:
        yield stream


def head_lines(path: str | PathLike, n: int = _PEEK_LINES,
               member: str | None = None) -> list[str]:
    """The first ``n`` lines of a (possibly compressed) text file (zip: :func:`zip_member`)."""
    try:
        with open_text(path, member) as stream:
            return [line.rstrip("\r\n") for line, _ in zip(stream, range(n), strict=False)]
    except (OSError, EOFError, zipfile.BadZipFile, ValueError) as exc:
        raise InputError(path, f"cannot read or decompress the file ({exc})") from None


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
