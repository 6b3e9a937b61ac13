"""Reading a small text input (CSV, TSV, JSON) whole, with the CLI's error contract: a folder, a
Parquet or other binary file, or bytes that are not UTF-8 are rejected by what they are, naming
the file (and the line of the first bad byte), never echoing the file's raw bytes."""

from __future__ import annotations

import json
from os import PathLike
from pathlib import Path

from bcead.errors import InputError

SNIFF_BYTES = 65_536
"""A NUL byte in this many leading bytes marks a binary file."""


def read_text(path: str | PathLike, expected: str) -> str:
    """The UTF-8 text of ``path``.

    Parameters
    ----------
    path : str or PathLike
        The input file.
    expected : str
        What the file should be, for the message, e.g. ``"a CSV trajectory"``.

    Raises
    ------
    InputError
        ``path`` is a folder, a Parquet file, a binary file or not UTF-8 text.
    FileNotFoundError
        ``path`` does not exist (the CLI names it).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "x.csv"
    >>> _ = p.write_bytes(b"PAR1....")
    >>> try:
    ...     read_text(p, "a CSV table")
    ... except InputError as exc:
    ...     print(exc.message)
    is a Parquet file, expected a CSV table
    """
    path = Path(path)
    if path.is_dir():
        raise InputError(path, f"is a folder, expected {expected}")
    data = path.read_bytes()
    if data.startswith(b"PAR1"):
        raise InputError(path, f"is a Parquet file, expected {expected}")
    if b"\x00" in data[:SNIFF_BYTES]:
        raise InputError(path, f"is a binary file, expected {expected}")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise InputError(path, f"is not UTF-8 text (byte 0x{data[exc.start]:02x}), expected "
                               f"{expected}", line=line) from None


def reject_binary(path: str | PathLike, expected: str) -> None:
    """Raise :class:`InputError` when ``path`` (decompressed if it is gzip, bz2, ...) is a
    Parquet or other binary file, so that no reader quotes its bytes; missing files and folders
    are left to the reader."""
    from bcead.files.compressed import compression_of, open_text

    path = Path(path)
    if not path.is_file():
        return
    if compression_of(path) is None:
        with path.open("rb") as stream:
            head = stream.read(SNIFF_BYTES)
        if head.startswith(b"PAR1"):
            raise InputError(path, f"is a Parquet file, expected {expected}")
        binary = b"\x00" in head
    else:
        try:
            with open_text(path) as stream:
                binary = "\x00" in stream.read(SNIFF_BYTES)
        except (OSError, EOFError, ValueError):
            return  # a damaged archive: the reader says so
    if binary:
        raise InputError(path, f"is a binary file, expected {expected}")


def read_json(path: str | PathLike, expected: str):
    """The JSON document in ``path`` (:func:`read_text`, then the line of a syntax error)."""
    try:
        return json.loads(read_text(path, expected))
    except json.JSONDecodeError as exc:
        raise InputError(path, f"not valid JSON ({exc.msg}), expected {expected}",
                         exc.lineno) from None


def check_last_line(path: str | PathLike, text: str, expected: str, *,
                    decimals: bool = True) -> None:
    """Reject a text table whose last line was cut off (a file truncated while being written,
    copied or downloaded).

    A file that ends with a line end is complete. In one that does not, the last line must have
    as many fields (separated by commas or blanks) as the line before it and, with
    ``decimals``, each number as many decimals as the same field there (the fixed-decimal
    layouts bcead writes and the ``sow X Y Z`` references use); otherwise the file was cut in
    the middle of its last line, which is named. Formats whose numbers have varying decimals
    (smartLoc) check the field count only.

    Raises
    ------
    InputError
        Naming ``path``, the last line and what was expected.

    Examples
    --------
    >>> check_last_line("t.csv", "a,b\\n1.25,2.50\\n1.50,2.75\\n", "rows")
    >>> try:
    ...     check_last_line("t.csv", "a,b\\n1.25,2.50\\n1.50,2.7", "rows")
    ... except InputError as exc:
    ...     print(exc.line, exc.message[:60])
    3 the last line has no line end and field 2 has 1 decimal(s) w
    """
    if not text or text.endswith(("\n", "\r")):
        return
    lines = text.splitlines()
    if not lines[-1].strip():
        return
    previous = next((ln for ln in reversed(lines[:-1]) if ln.strip()), None)
    if previous is None:
        return
    problem = _shape_change(_fields(previous), _fields(lines[-1]), decimals)
    if problem:
        raise InputError(path, f"the last line has no line end and {problem}: the file looks "
                               f"cut off; expected {expected}", line=len(lines))


def _fields(line: str) -> list[str]:
    return [f for f in line.replace(",", " ").split()]


def _decimals(token: str) -> int | None:
    """Digits after the decimal point of a number token (None: not a number)."""
    try:
        float(token)
    except ValueError:
        return None
    mantissa = token.lower().split("e")[0]
    return len(mantissa.partition(".")[2])


def _shape_change(before: list[str], last: list[str], decimals: bool) -> str | None:
    if len(last) != len(before):
        return f"{len(last)} field(s) where the line before has {len(before)}"
    if not decimals:
        return None
    for k, (a, b) in enumerate(zip(before, last, strict=True)):
        da, db = _decimals(a), _decimals(b)
        if da is not None and db is not None and da != db:
            return f"field {k + 1} has {db} decimal(s) where the line before has {da}"
    return None
