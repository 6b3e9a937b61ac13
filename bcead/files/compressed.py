"""Open plain or compressed (gzip, bz2, zip, xz, Unix ``.Z``) text files, told by magic bytes.

A zip archive holding one file is read as that file. One holding several is read through the
member whose file name contains a hint (:func:`zip_member`): libRSF's UrbanNav archives hold one
``*Input*`` (sensor data) and one ``*GT*`` file (ground truth; the hints are
:data:`bcead.io.sniff.INPUT_MEMBER` and ``TRUTH_MEMBER``), so the same archive serves as
observation file and as reference.
"""

from __future__ import annotations

import bz2
import codecs
import contextlib
import gzip
import io
import lzma
import zipfile
import zlib
from collections.abc import Iterator
from os import PathLike
from pathlib import Path
from typing import IO, TextIO

from bcead.errors import InputError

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
        files, e.g. ``Input`` or ``GT`` (:mod:`bcead.io.sniff`).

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
    """Open a plain or gzip/bz2/zip/xz-compressed text file for reading (ASCII, lenient; a
    plain file's UTF-8 byte-order mark skipped).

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
    if opener is not None:
        with opener(path, "rt", encoding="ascii", errors="replace") as stream:
            yield stream
        return
    with open(path, "rb") as raw:
        if raw.read(len(codecs.BOM_UTF8)) != codecs.BOM_UTF8:  # a byte-order mark is no text
            raw.seek(0)
        yield io.TextIOWrapper(raw, encoding="ascii", errors="replace")


@contextlib.contextmanager
def damaged_stream(path: str | PathLike) -> Iterator[None]:
    """Raise :class:`InputError` naming ``path`` when reading it inside the block fails on a
    damaged compressed stream (truncated or corrupt gzip, bz2, xz or zip); a missing or
    unreadable file is left to the caller."""
    try:
        yield
    except (EOFError, zlib.error, lzma.LZMAError, zipfile.BadZipFile) as exc:
        raise InputError(path, f"cannot read or decompress the file ({exc})") from None
    except OSError as exc:  # gzip.BadGzipFile, bz2's "Invalid data stream": no file name
        if exc.filename is not None or compression_of(path) is None:
            raise
        raise InputError(path, f"cannot read or decompress the file ({exc})") from None


def head_lines(path: str | PathLike, n: int = _PEEK_LINES,
               member: str | None = None) -> list[str]:
    """The first ``n`` lines of a (possibly compressed) text file (zip: :func:`zip_member`)."""
    try:
        with open_text(path, member) as stream:
            return [line.rstrip("\r\n") for line, _ in zip(stream, range(n), strict=False)]
    except (OSError, EOFError, zipfile.BadZipFile, ValueError) as exc:
        raise InputError(path, f"cannot read or decompress the file ({exc})") from None
