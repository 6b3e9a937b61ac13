"""Files with generated parts (README tables, the config schema): splice, check and write them.

A generated part sits between two marker lines; :func:`splice` replaces what lies between them,
and :func:`main` is the ``--write`` / ``--check`` command line shared by every generator.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Mapping
from pathlib import Path

from bcead.files.atomic import write_text

Renderers = Mapping[Path, Callable[[str], str]]
"""Relative path -> a function from the file's current text to its regenerated text."""


def splice(current: str, begin: str, end: str, block: str, where: Path | str) -> str:
    """``current`` with the text between the markers ``begin`` and ``end`` replaced by ``block``
    (the markers themselves are kept only if ``block`` carries them)."""
    if begin not in current or end not in current:
        raise ValueError(f"{where}: the markers of the generated part are missing ({begin!r})")
    head, rest = current.split(begin, 1)
    return head + block + rest.split(end, 1)[1]


def outdated(root: Path, renderers: Renderers) -> list[Path]:
    """The files under ``root`` that differ from what their renderer writes."""
    stale = []
    for path, render in renderers.items():
        text = (root / path).read_text(encoding="utf-8")
        if text != render(text):
            stale.append(path)
    return stale


def write(root: Path, renderers: Renderers) -> None:
    """Regenerate every file under ``root`` (atomically)."""
    for path, render in renderers.items():
        write_text(root / path, render((root / path).read_text(encoding="utf-8")))


def main(argv: list[str] | None, description: str, renderers: Callable[[Path], Renderers],
         root: Path, command: str) -> int:
    """``--write`` regenerates the files, ``--check`` exits 1 naming each stale one."""
    parser = argparse.ArgumentParser(description=description)
    mode = parser.add_mutually_exclusive_group(required=True)
    mode.add_argument("--write", action="store_true", help="regenerate the files")
    mode.add_argument("--check", action="store_true", help="exit 1 if a file is out of date")
    parser.add_argument("--root", type=Path, default=root, help="project folder")
    args = parser.parse_args(argv)
    files = renderers(args.root)
    if args.write:
        write(args.root, files)
        return 0
    stale = outdated(args.root, files)
    for path in stale:
        print(f"{args.root / path} is out of date: run {command}", file=sys.stderr)
    return 1 if stale else 0
