"""Data shipped inside the package, usable with no download and no mirror.

``bcead/data/embedded/`` holds the first half (142 s, 686 epochs) of the real smartLoc drive
through Berlin Potsdamer Platz in its two preprocessings (the receiver's and RTKLIB's), gzip
compressed, with their licence (CC BY-SA 4.0) and attribution (``smartloc-part1/README.md``).
``MANIFEST.tsv`` lists every embedded file with the SHA-1 of its UNCOMPRESSED content, which
:func:`embedded_path` checks before handing the file out.

Examples
--------
>>> "smartloc-part1/Berlin_Potsdamer_Platz_part1_GT.txt.gz" in embedded_names()
True
>>> embedded_path("smartloc-part1/Berlin_Potsdamer_Platz_part1_GT.txt.gz").name
'Berlin_Potsdamer_Platz_part1_GT.txt.gz'
"""

from __future__ import annotations

import csv
import gzip
import hashlib
from functools import cache
from pathlib import Path

from bcead.errors import InputError

EMBEDDED_ROOT = Path(__file__).with_name("embedded")
"""Folder of the embedded files (inside the installed package)."""
_MANIFEST = EMBEDDED_ROOT / "MANIFEST.tsv"


@cache
def _manifest() -> dict[str, dict[str, str]]:
    with open(_MANIFEST, encoding="utf-8", newline="") as handle:
        return {row["name"]: row for row in csv.DictReader(handle, delimiter="\t")}


def embedded_names() -> list[str]:
    """Names (relative paths under :data:`EMBEDDED_ROOT`) of every embedded data file."""
    return sorted(_manifest())


@cache
def _verified(name: str) -> Path:
    path = EMBEDDED_ROOT / name
    with gzip.open(path, "rb") as handle:
        digest = hashlib.file_digest(handle, "sha1").hexdigest()
    if digest != _manifest()[name]["sha1"]:
        raise InputError(path, f"embedded file is damaged: SHA-1 of its content {digest}, "
                               f"expected {_manifest()[name]['sha1']} (reinstall bcead)")
    return path


def embedded_path(name: str) -> Path:
    """The verified path of embedded file ``name`` (a key of :func:`embedded_names`)."""
    if name not in _manifest():
        raise InputError(None, f"unknown embedded file '{name}', expected one of "
                               f"{embedded_names()}")
    return _verified(name)
